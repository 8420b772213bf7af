#pragma once
// A convergence study (studies/convergence_study.hpp) plotted with gnuplot (pngcairo) into a
// PNG: the maximum relative error against wall time, log-log, one series per method (static CG
// per preconditioner, every dynamic variant, nonlinear), the reference as a vertical line (its
// error against itself is zero) and dotted lines at the thresholds 1e-6 and 1e-10. gnuplot runs
// as app/gnuplot.hpp runs it (every text quoted, a private temporary folder, no shell); the PNG
// is written with write_file_atomically.
#include <string>
#include <vector>

#include "studies/convergence_study.hpp"

namespace qrl::internal {

// rows: in study order (time order within each method). reference_wall: where the reference's
// line is drawn, seconds (none unless finite and > 0); reference_label: its text; title: plain
// text. Throws qrl::Error if gnuplot cannot be run or fails, or the file cannot be written.
void plot_convergence_png(const std::string& path, const std::vector<ConvergenceRow>& rows,
                          double reference_wall, const std::string& reference_label,
                          const std::string& title);

// The PNG of a study just run (its reference row first).
void plot_convergence_png(const std::string& path, const ConvergenceStudy& study);

// --from-csv: the PNG of an earlier run, from its CSV (read_convergence_csv) alone. Throws
// qrl::InvalidInput for a CSV it cannot read, as plot_convergence_png otherwise.
void replot_convergence_csv(const std::string& csv, const std::string& path);

}  // namespace qrl::internal
