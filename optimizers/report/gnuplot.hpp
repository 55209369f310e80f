#pragma once
// Plots as files: each plot is a gnuplot script (STEM.gp) next to its data files, rendered to STEM.png
// when gnuplot is installed. Without gnuplot the scripts and data stay, so the plots can be made later
// with `gnuplot STEM.gp` in the report directory.
#include <filesystem>
#include <string>
#include <vector>

namespace demcal::optimizers {

struct PlotOutput {
  std::string png;     // file name relative to the report directory
  std::string script;  // likewise
  bool rendered = false;
  std::string message;  // why it was not rendered
};

// The terminal line to use ("set terminal pngcairo ..." or "set terminal png ..."), empty when gnuplot
// cannot be run. Probed once per process.
const std::string& gnuplot_terminal();

// Writes STEM.gp (terminal and output lines, then `body`) in `dir` and, if `render`, runs gnuplot there.
PlotOutput render_gnuplot(const std::filesystem::path& dir, const std::string& stem, const std::string& body,
                          bool render = true, int width = 900, int height = 600);

// Pieces of gnuplot scripts and data files.
// A number for a data file or a script, with every digit ("nan" when not finite, which gnuplot skips).
std::string gnuplot_number(double v);
// A number for a label: four significant digits.
std::string gnuplot_short_number(double v);
// A single-quoted gnuplot string holding `text` verbatim.
std::string gnuplot_quoted(const std::string& text);
// "NAME(x) = c0 + c1*x + ..." from ascending coefficients, with a newline.
std::string gnuplot_polynomial(const std::string& name, const std::vector<double>& ascending);

// Writes `text` to dir/name, throwing naming the file on failure.
void write_text_file(const std::filesystem::path& dir, const std::string& name, const std::string& text);

}  // namespace demcal::optimizers
