#include "optimizers/report/gnuplot.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <stdexcept>

namespace demcal::optimizers {

namespace {

std::string shell_quote(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

bool runs(const std::string& command) { return std::system((command + " >/dev/null 2>&1").c_str()) == 0; }

}  // namespace

const std::string& gnuplot_terminal() {
  static std::once_flag once;
  static std::string terminal;
  std::call_once(once, [] {
    if (!runs("gnuplot --version")) return;
    terminal = runs("gnuplot -e 'set terminal pngcairo'")
                   ? "pngcairo"
                   : (runs("gnuplot -e 'set terminal png'") ? "png" : "");
  });
  return terminal;
}

void write_text_file(const std::filesystem::path& dir, const std::string& name, const std::string& text) {
  const auto file = dir / name;
  std::ofstream out(file);
  if (!out) throw std::runtime_error("cannot write '" + file.string() + "'");
  out << text;
  if (!out) throw std::runtime_error("writing '" + file.string() + "' failed");
}

PlotOutput render_gnuplot(const std::filesystem::path& dir, const std::string& stem, const std::string& body,
                          bool render, int width, int height) {
  PlotOutput out;
  out.png = stem + ".png";
  out.script = stem + ".gp";
  static const std::string none;
  const std::string& terminal = render ? gnuplot_terminal() : none;
  const std::string chosen = terminal.empty() ? "pngcairo" : terminal;
  const std::string script = "set terminal " + chosen + " size " + std::to_string(width) + "," +
                             std::to_string(height) + (chosen == "pngcairo" ? " font 'Sans,10'" : "") +
                             "\nset termoption noenhanced\nset output '" + out.png + "'\n" + body +
                             "\nunset output\n";
  write_text_file(dir, out.script, script);
  if (!render) {
    out.message = "not rendered (plots switched off); run `gnuplot " + out.script + "` here to draw it";
    return out;
  }
  if (terminal.empty()) {
    out.message =
        "gnuplot is not installed (or has no PNG terminal); run `gnuplot " + out.script + "` here to draw it";
    return out;
  }
  const std::string command = "cd " + shell_quote(dir.string()) + " && gnuplot " + shell_quote(out.script) +
                              " >" + shell_quote(stem + ".log") + " 2>&1";
  out.rendered = std::system(command.c_str()) == 0 && std::filesystem::exists(dir / out.png);
  if (out.rendered) {
    std::error_code ec;
    std::filesystem::remove(dir / (stem + ".log"), ec);
  } else {
    out.message = "gnuplot failed on " + out.script + " (see " + stem + ".log)";
  }
  return out;
}

std::string gnuplot_number(double v) {
  if (!std::isfinite(v)) return "nan";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.10g", v);
  return buffer;
}

std::string gnuplot_short_number(double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.4g", v);
  return buffer;
}

std::string gnuplot_quoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

std::string gnuplot_polynomial(const std::string& name, const std::vector<double>& ascending) {
  std::string f = name + "(x) = 0";
  for (std::size_t c = 0; c < ascending.size(); ++c)
    f += " + (" + gnuplot_number(ascending[c]) + ")" + (c == 0 ? "" : "*x**" + std::to_string(c));
  return f + "\n";
}

}  // namespace demcal::optimizers
