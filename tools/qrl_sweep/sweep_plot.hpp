#pragma once
// A sweep plotted with gnuplot (pngcairo) into a PNG: the mean of a quantity against the swept
// parameter (or against another quantity, e.g. angle springs per particle), error bars of one
// standard error, optionally a second quantity on the right axis, horizontal reference lines and
// a dashed line where the lattice turns unstable. gnuplot runs as app/gnuplot.hpp runs it (every
// text quoted, a private temporary folder, no shell); the PNG is written with
// write_file_atomically, so the target is either the old file or the complete new one.
#include <string>
#include <vector>

#include "qrl/sweep.hpp"

namespace qrl::internal {

struct SweepPlot {
  std::string x = "value";  // "value" (the swept parameter) or a quantity of sweep_quantities()
  std::string y = "eta";    // a quantity of sweep_quantities()
  std::string y2;           // optional, on the right axis
  std::vector<double> hlines;  // horizontal reference lines of y
  std::string title;        // plain text (no enhanced markup); "" → from the fixed parameters
  std::string xrange, yrange;  // gnuplot ranges, e.g. "0.6:0.8" ("" → automatic)
  int width = 900, height = 600;
};

// A plot range option's text (--plot-xrange LO:HI, two finite numbers, LO < HI) as SweepPlot's
// xrange/yrange take it; "" for "". Throws qrl::InvalidInput naming the flag otherwise.
std::string plot_range(const std::string& flag, const std::string& text);

// Throws qrl::InvalidInput for an unknown quantity, qrl::Error if gnuplot cannot be run or fails
// (its messages are in the text) or the file cannot be written.
void plot_sweep_png(const std::string& path, const SweepResult& result, const SweepPlot& plot);

// The gnuplot label of a quantity or parameter (enhanced text), e.g. "{/Symbol h}".
std::string plot_label(const std::string& quantity);

}  // namespace qrl::internal
