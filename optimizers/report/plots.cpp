#include "optimizers/report/plots.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace demcal::optimizers {

namespace {

std::string num(double v) { return gnuplot_number(v); }
std::string short_num(double v) { return gnuplot_short_number(v); }
std::string quoted(const std::string& text) { return gnuplot_quoted(text); }

}  // namespace

PlotOutput plot_convergence(const SessionResult& session, const std::filesystem::path& dir,
                            const PlotSettings& settings) {
  std::ostringstream plot;
  // Errors of an exact fit are 0, which a log axis cannot show.
  constexpr double kFloor = 1e-12;
  for (std::size_t s = 0; s < session.strategies.size(); ++s) {
    const auto& r = session.strategies[s];
    const std::string file = "convergence_" + std::to_string(s + 1) + ".dat";
    std::ostringstream data;
    data << "# " << r.strategy << ": rig_runs error best_so_far\n";
    double best = INFINITY;
    for (const auto& h : r.history) {
      if (std::isfinite(h.error)) best = std::min(best, h.error);
      data << h.rig_runs << " " << num(std::max(h.error, kFloor)) << " " << num(std::max(best, kFloor))
           << "\n";
    }
    write_text_file(dir, file, data.str());
    plot << (s == 0 ? "plot " : ", \\\n     ");
    if (r.history.size() <= 1) {
      plot << quoted(file) << " using 1:2 with points pt 9 ps 2.5 title "
           << quoted((r.strategy) + " (final pick)");
    } else {
      plot << quoted(file) << " using 1:3 with steps lw 2 title " << quoted((r.strategy) + " (best so far)")
           << ", '' using 1:2 with points pt 7 ps 0.4 notitle";
    }
  }
  if (session.strategies.empty()) plot << "plot 1/0 notitle";
  const std::string body =
      "set title 'Study error against rig runs requested'\n"
      "set xlabel 'rig runs'\nset ylabel 'error (weighted sum of squared residuals)'\n"
      "set logscale y\nset grid\nset key outside right top\nset xrange [0:*]\n" +
      plot.str() + "\n";
  return render_gnuplot(dir, "convergence", body, settings.render, 1000, 600);
}

std::vector<PlotOutput> plot_sweeps(const PaperDetails& paper, const std::filesystem::path& dir,
                                    const PlotSettings& settings) {
  std::vector<PlotOutput> outputs;
  for (std::size_t i = 0; i < paper.sweeps.size(); ++i) {
    const auto& s = paper.sweeps[i];
    const std::string stem = "sweep_" + std::to_string(i + 1);
    std::ostringstream data;
    data << "# " << s.settings.parameter << " " << s.settings.observable << "_mean std n\n";
    for (const auto& p : s.points)
      data << num(p.x) << " " << num(p.mean) << " " << num(std::isfinite(p.std) ? p.std : 0.0) << " " << p.n
           << "\n";
    write_text_file(dir, stem + ".dat", data.str());

    const std::string f = gnuplot_polynomial("f", s.fit.coefficients);
    const double pad = 0.05 * (s.settings.to - s.settings.from);
    char r2[32];
    std::snprintf(r2, sizeof r2, "%.4f", s.fit.r2);
    std::ostringstream body;
    body << f << "set title " << quoted(("Sweep of " + s.settings.parameter + " on rig " + s.settings.rig))
         << "\n"
         << "set xlabel " << quoted((s.settings.parameter)) << "\nset ylabel "
         << quoted((s.settings.observable)) << "\nset grid\nset key left top\n"
         << "set xrange [" << num(s.settings.from - pad) << ":" << num(s.settings.to + pad) << "]\n"
         << "set arrow 1 from first " << num(s.calibrated) << ", graph 0 to first " << num(s.calibrated)
         << ", graph 1 nohead dt 3 lc rgb 'dark-green'\n"
         << "set label 1 " << quoted("calibrated " + short_num(s.calibrated)) << " at first "
         << num(s.calibrated) << ", graph 0.05 offset 1,0 tc rgb 'dark-green'\n"
         << "plot " << quoted(stem + ".dat")
         << " using 1:2:3 with yerrorbars pt 7 title 'simulated mean +- std', \\\n"
         << "     f(x) lw 2 title " << quoted("fit, R^2 = " + std::string(r2)) << ", \\\n"
         << "     " << num(s.measured) << " dt 2 lw 2 lc rgb 'red' title "
         << quoted("measured " + short_num(s.measured)) << "\n";
    outputs.push_back(render_gnuplot(dir, stem, body.str(), settings.render, 800, 550));
  }
  return outputs;
}

PlotOutput plot_response_surface(const PaperDetails& paper, const std::filesystem::path& dir,
                                 const PlotSettings& settings) {
  const auto k = static_cast<Eigen::Index>(paper.factor_parameters.size());
  if (k < 2 || paper.pick_coded.size() != k || paper.rsm.surface.terms.empty()) {
    PlotOutput none;
    none.message = "no response-surface plot: the design has fewer than two factors";
    return none;
  }
  // Axes: the second and third factors (B, C) at the picked first factor (A); with two factors, A and B.
  const Eigen::Index ax = k >= 3 ? 1 : 0, ay = k >= 3 ? 2 : 1;
  const int n = 61;
  std::ostringstream data;
  data << "# " << paper.factor_parameters[ax] << " " << paper.factor_parameters[ay] << " predicted\n";
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      Eigen::VectorXd c = paper.pick_coded;
      c[ax] = paper.coded_lower[ax] + (paper.coded_upper[ax] - paper.coded_lower[ax]) * i / (n - 1);
      c[ay] = paper.coded_lower[ay] + (paper.coded_upper[ay] - paper.coded_lower[ay]) * j / (n - 1);
      const Eigen::VectorXd x = natural_point(c, paper.coding);
      data << num(x[ax]) << " " << num(x[ay]) << " " << num(paper.rsm.surface.predict(c)) << "\n";
    }
    data << "\n";
  }
  write_text_file(dir, "response_surface.dat", data.str());
  write_text_file(dir, "response_surface_pick.dat",
                  num(paper.pick_natural[ax]) + " " + num(paper.pick_natural[ay]) + "\n");

  std::string title = "Response surface of " + paper.observable + " over " + paper.factor_parameters[ax] +
                      " and " + paper.factor_parameters[ay];
  if (k >= 3) title += " at " + paper.factor_parameters[0] + " = " + short_num(paper.pick_natural[0]);
  std::ostringstream body;
  body << "set view map\nset contour base\nset cntrparam levels discrete " << num(paper.target)
       << "\nunset surface\nset table 'response_surface_contour.dat'\n"
       << "splot 'response_surface.dat' using 1:2:3 with lines notitle\nunset table\nunset contour\n"
       << "set title " << quoted((title)) << "\n"
       << "set xlabel " << quoted((paper.factor_parameters[ax])) << "\nset ylabel "
       << quoted((paper.factor_parameters[ay])) << "\nset cblabel " << quoted((paper.observable))
       << "\nset key outside bottom center horizontal\nset autoscale fix\n"
       << "plot 'response_surface.dat' using 1:2:3 with image notitle, \\\n"
       << "     'response_surface_contour.dat' using 1:2 with lines lw 2 lc rgb 'white' title "
       << quoted("predicted = measured " + short_num(paper.target)) << ", \\\n"
       << "     'response_surface_pick.dat' using 1:2 with points pt 7 ps 1.8 lc rgb 'black' title 'pick'\n";
  return render_gnuplot(dir, "response_surface", body.str(), settings.render, 850, 700);
}

}  // namespace demcal::optimizers
