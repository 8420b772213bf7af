#include "qrl_convergence/convergence_table.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <ostream>
#include <sstream>

#include "common/text.hpp"
#include "qrl/error.hpp"

namespace qrl::internal {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool cholmod_reference(const ConvergenceOptions& options) {
  return options.reference == ConvergenceReference::cholmod;
}

// Splits one CSV line (RFC 4180: fields with commas or quotes are quoted, "" is a quote).
std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> f(1);
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        f.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        f.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      f.emplace_back();
    } else {
      f.back() += c;
    }
  }
  return f;
}

// The CSV's columns, as its header names them.
constexpr std::array<const char*, 13> kColumns = {
    "method", "setting", "wall_time_s", "rel_err_C11", "rel_err_C12", "rel_err_C44", "max_rel_err",
    "cpu_time_s", "C11", "C12", "C44", "reference", "detail"};

// One data row of write_convergence_csv (the reference column is not read: the setting says
// which row is the reference). Its texts are kept escaped: they are shown (messages, the plot).
// A number field is a whole number or "nan", never a prefix read as one.
ConvergenceRow parse_row(const std::string& line, const std::string& where) {
  const std::vector<std::string> f = split_csv(line);
  if (f.size() != kColumns.size())
    throw InvalidInput(where + ": expected " + std::to_string(kColumns.size()) + " fields, not " +
                       std::to_string(f.size()) + ": " + quoted_text(line));
  auto num = [&](std::size_t column) {
    const std::string& t = f[column];
    if (t == "nan") return kNaN;
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (t.empty() || end != t.c_str() + t.size())
      throw InvalidInput(where + ": " + kColumns[column] + " = " + quoted_text(t) + " is not a number (or nan)");
    return v;
  };
  ConvergenceRow r;
  r.method = escaped(f[0]);
  r.setting = escaped(f[1]);
  r.wall = num(2);
  r.err11 = num(3);
  r.err12 = num(4);
  r.err44 = num(5);
  r.max_err = num(6);
  r.cpu = num(7);
  r.C = {num(8), num(9), num(10)};
  r.is_reference = r.setting.find("reference") != std::string::npos;
  r.detail = escaped(f[12]);
  return r;
}

std::string environment(const char* name) {
  const char* value = std::getenv(name);
  return value ? value : "(unset)";
}

}  // namespace

std::string convergence_reference_text(const ConvergenceOptions& options) {
  return cholmod_reference(options)
             ? "static CHOLMOD"
             : fmt::format("static CG ({}) at tolerance {:.0e}", to_string(options.preconditioners.front()),
                           options.reference_cg_tolerance);
}

std::string convergence_title(const ConvergenceStudy& study) {
  const QrlParameters& p = study.options.lattice;
  return fmt::format(
      "N = {} ({} particles), k_dev = {:g}{}; reference: {}", p.cells, study.particles, p.kdev,
      has_angle_springs(p) ? fmt::format(", c_phi0 = {:g}, L_min = {:g}", p.c_phi0, p.L_min) : "",
      convergence_reference_text(study.options));
}

std::string convergence_summary_text(const ConvergenceStudy& study, const ConvergenceSummary& summary) {
  const auto& options = study.options;
  const ConvergenceRow& ref = study.rows.front();
  std::ostringstream out;
  out << fmt::format("reference: {} ({:.3f} s, cpu {:.3f} s): C11 {:.12g}, C12 {:.12g}, C44 {:.12g}\n",
                     convergence_reference_text(options), ref.wall, ref.cpu, ref.C.C11, ref.C.C12,
                     ref.C.C44);
  for (int clock = 0; clock < 2; ++clock) {
    const bool cpu = clock == 1;
    out << fmt::format("static to max_rel_err <= 1e-10 ({}): {:.4f} s (fastest of {}; CG alone {:.4f} s",
                       cpu ? "cpu" : "wall", summary.static_1e10[clock],
                       cholmod_reference(options) ? "CHOLMOD and CG" : "CG", summary.cg_1e10[clock]);
    for (size_t k = 0; k < options.preconditioners.size(); ++k)
      out << fmt::format("; {} {:.4f} s", to_string(options.preconditioners[k]),
                         summary.per_preconditioner[k][static_cast<size_t>(clock)]);
    out << ")\n";
  }
  for (const auto& d : summary.dynamic) {
    out << fmt::format("{}: at convergence {:.3f} s (cpu {:.3f} s) with error {:.2e}; smallest error {:.2e}",
                       d.method, d.last ? d.last->wall : kNaN, d.last ? d.last->cpu : kNaN,
                       d.last ? d.last->max_err : kNaN, d.smallest_error);
    for (int clock = 0; clock < 2; ++clock) {
      const double t6 = d.to_1e6[clock];
      out << fmt::format("; {}: to max_rel_err <= 1e-6 (and staying there) {}, key ratio "
                         "t_dyn(1e-6)/t_static(1e-10) = {}",
                         clock == 1 ? "cpu" : "wall",
                         std::isnan(t6) ? std::string("never") : fmt::format("{:.3f} s", t6),
                         std::isnan(t6) ? std::string("n/a") : fmt::format("{:.1f}", d.ratio[clock]));
    }
    out << "\n";
  }
  for (const auto& r : study.rows)
    if (r.method == "nonlinear")
      out << fmt::format("nonlinear: {:.3f} s (cpu {:.3f} s), {}\n", r.wall, r.cpu,
                         std::isnan(r.max_err) ? r.detail : fmt::format("max_rel_err {:.2e}", r.max_err));
  return out.str();
}

void write_convergence_csv(std::ostream& out, const ConvergenceStudy& study,
                           const std::string& preconditioner_text, const std::string& summary_text) {
  const auto& o = study.options;
  const QrlParameters& p = o.lattice;
  out << "# qrl-convergence: " << convergence_title(study) << "\n";
  out << fmt::format("# lattice: cells {}, kdev {:g}, acut {:g}, cphi0 {:g}, lmin {:g}, seed {}, "
                     "realization 0; {} particles, {} bonds, {} angle springs\n",
                     p.cells, p.kdev, p.a_cut, p.c_phi0, p.L_min, p.seed, study.particles,
                     study.bonds, study.angles);
  out << fmt::format("# threads: OMP_NUM_THREADS={} OPENBLAS_NUM_THREADS={}; CG "
                     "preconditioner(s): {}; dynamic: dt and friction of the paper (c_L, d_min/d "
                     "= 1 - k_dev), checkpoints every {} steps, tolerance {:g}\n",
                     environment("OMP_NUM_THREADS"), environment("OPENBLAS_NUM_THREADS"),
                     preconditioner_text, o.checkpoint_interval, o.dynamic_tolerance);
  out << "# errors: |C - C_ref|/|C_ref| for C11 = C_11, C12 = mean(C_21, C_31), C44 = C_66 (the "
         "paper's load cases e_1 and e_6; static with Components::cubic)\n";
  out << "# wall_time_s: static and nonlinear the whole call on the generated network; dynamic "
         "at steps=s the sum over the runs the estimate uses (e_1 and e_6; +-eps for central) "
         "of each run's wall time up to step min(s, its final step), a run starting when the "
         "previous run of the same call ended\n";
  std::istringstream summary(summary_text);
  for (std::string line; std::getline(summary, line);) out << "# " << line << "\n";
  for (std::size_t c = 0; c < kColumns.size(); ++c) out << (c ? "," : "") << kColumns[c];
  out << "\n";
  const char* reference = cholmod_reference(o) ? "cholmod" : "cg";
  for (const auto& r : study.rows)
    out << fmt::format("{},{},{:.6f},{:.6e},{:.6e},{:.6e},{:.6e},{:.6f},{:.15g},{:.15g},{:.15g},{},{}\n",
                       csv_field(r.method), csv_field(r.setting), r.wall, r.err11, r.err12,
                       r.err44, r.max_err, r.cpu, r.C.C11, r.C.C12, r.C.C44, reference,
                       csv_field(r.detail));
}

ConvergenceTable read_convergence_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InvalidInput("--from-csv: cannot read " + path);
  ConvergenceTable table;
  std::string line;
  bool header = false;
  for (int line_number = 1; std::getline(in, line); ++line_number) {
    if (line.rfind("# qrl-convergence: ", 0) == 0 && table.title.empty()) {
      table.title = escaped(line.substr(19));
    } else if (line.empty() || line[0] == '#') {
      continue;
    } else if (!header) {
      header = true;  // the column names
    } else {
      table.rows.push_back(parse_row(line, "--from-csv " + path + " line " + std::to_string(line_number)));
    }
  }
  if (table.rows.empty()) throw InvalidInput("--from-csv: no rows in " + path);
  return table;
}

}  // namespace qrl::internal
