// qrl-extreme: stiff and extreme cases of the static stiffness (issue 4 §5), as a markdown report.
// Every case is either solved accurately — shown by diagnostics (CHOLMOD residual and rcond) and
// by independent checks (long double, CG, the nonlinear path, exact closed forms and scaling
// laws) — or refused with a clear message. The cases and checks are the study
// src/studies/extreme_cases.hpp; the report's layout is src/app/extreme_report.hpp. This tool
// parses the options, checks memory, runs the study with progress on stderr and writes the
// report (stdout, and --markdown FILE). Exit status 5 when a case was solved wrong.
//
//   qrl-extreme --markdown docs/extreme_cases.md
#include <CLI/CLI.hpp>
#include <algorithm>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "app/atomic_file.hpp"
#include "app/process_startup.hpp"
#include "app/cli_numbers.hpp"
#include "qrl_extreme/extreme_report.hpp"
#include "app/output_paths.hpp"
#include "app/resources.hpp"
#include "app/tool_main.hpp"
#include "qrl/error.hpp"
#include "qrl/stiffness.hpp"
#include "studies/extreme_cases.hpp"

namespace {

int run(int argc, char** argv) {
  qrl::internal::ExtremeStudyOptions study;
  bool quiet = false;
  qrl::internal::NumberOptions numbers;
  std::string markdown_file, bisect_list = "4,5,6";
  CLI::App app{
      "qrl-extreme: stiff and extreme cases of the static stiffness, each solved "
      "accurately (with diagnostics and independent checks) or refused; a markdown "
      "report"};
  app.set_help_flag("-h,--help", "Print this help and exit");
  numbers.add_int(app, "--cells", study.cells,
                  "cells per side of the case lattices (dense long-double check: keep small)",
                  3, 5, false);
  numbers.add_uint64(app, "--seed", study.seed, "random seed (realization 0)", false);
  app.add_option("--bisect-cells", bisect_list, "comma-separated N for the stability bisection")
      ->capture_default_str();
  app.add_option("--markdown", markdown_file, "write the report to FILE");
  app.add_flag("-q,--quiet", quiet, "no progress on stderr");
  if (const auto stop = qrl::internal::parse_command_line(app, argc, argv, "qrl-extreme",
                                                          qrl::internal::kSeeHelp))
    return *stop;
  qrl::internal::check_file_options(app, {}, {"--markdown"});
  numbers.convert();
  study.bisect_cells.clear();
  {
    std::stringstream in(bisect_list);
    std::string item;
    while (std::getline(in, item, ',')) {
      const long long n = qrl::internal::parse_integer("--bisect-cells", item, "integers 3..8");
      if (n < 3 || n > 8)
        throw qrl::InvalidInput("--bisect-cells: " + item + " is out of range: allowed is 3..8");
      study.bisect_cells.push_back(static_cast<int>(n));
    }
  }
  // The cases relative to the thresholds need the bisection at the case lattice's own N.
  if (std::find(study.bisect_cells.begin(), study.bisect_cells.end(), study.cells) ==
      study.bisect_cells.end())
    study.bisect_cells.insert(study.bisect_cells.begin(), study.cells);
  {
    // The largest case: the bisection's largest N, by CHOLMOD, with negative angle springs.
    qrl::QrlParameters largest =
        qrl::internal::extreme_lattice(study.cells, study.seed, 0.67, -0.11, 1.0);
    largest.cells = *std::max_element(study.bisect_cells.begin(), study.bisect_cells.end());
    qrl::StaticOptions sizing;
    sizing.solver = qrl::LinearSolver::cholmod;
    qrl::internal::require_memory(
        qrl::internal::lattice_memory_case(largest, qrl::StiffnessMethod::static_response, sizing, 1, 1),
        "N = " + std::to_string(largest.cells));
  }
  study.progress = [quiet](const std::string& line) {
    if (!quiet) std::cerr << "qrl-extreme: " << line << std::endl;
  };
  // After each group, its rows as they will appear in the table.
  size_t shown = 0;
  study.group_done = [&](const std::vector<qrl::internal::ExtremeOutcome>& rows) {
    for (; shown < rows.size(); ++shown)
      study.progress(qrl::internal::extreme_row_text(rows[shown]));
  };
  std::string command = "qrl-extreme";
  for (int i = 1; i < argc; ++i) command += std::string(" ") + argv[i];

  const qrl::internal::ExtremeStudy result = qrl::internal::run_extreme_cases(study);
  const std::string md = qrl::internal::extreme_cases_markdown(result, command);
  std::cout << md;
  if (!markdown_file.empty())
    qrl::internal::write_file_atomically(markdown_file, [&](std::ostream& out) { out << md; });
  const int wrong = result.wrong();
  if (wrong > 0) std::cerr << "qrl-extreme: " << wrong << " case(s) solved wrong (see the table)\n";
  return wrong > 0 ? 5 : 0;
}

}  // namespace

int main(int argc, char** argv) { return qrl::internal::tool_main("qrl-extreme", run, argc, argv); }
