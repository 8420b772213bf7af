// The sweep CSV tables (the format is described in studies/sweep_csv.hpp): written by qrl-sweep, read
// back by qrl-sweep --replot.
#include "studies/sweep_csv.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <istream>
#include <limits>
#include <map>
#include <ostream>

#include "qrl/error.hpp"
#include "qrl/stiffness.hpp"
#include "common/text.hpp"

namespace qrl::internal {

namespace {

std::string csv_quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += (c == '\n' || c == '\r') ? ' ' : c;
  }
  return out + "\"";
}

std::string number(double v) {
  if (!std::isfinite(v)) return "nan";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

const std::vector<std::string> kStatNames = {"C11", "C12", "C44", "eta", "nu", "E", "A_U"};

// Splits a CSV line (fields may be quoted; "" inside quotes is a quote).
std::vector<std::string> split_csv(const std::string& line, int line_number) {
  std::vector<std::string> fields;
  std::string field;
  bool quoted = false, was_quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"') {
        if (i + 1 < line.size() && line[i + 1] == '"') {
          field += '"';
          ++i;
        } else {
          quoted = false;
        }
      } else {
        field += c;
      }
    } else if (c == '"' && field.empty() && !was_quoted) {
      quoted = was_quoted = true;
    } else if (c == ',') {
      fields.push_back(field);
      field.clear();
      was_quoted = false;
    } else {
      field += c;
    }
  }
  if (quoted) throw InvalidInput("sweep CSV line " + std::to_string(line_number) + ": unterminated quote");
  fields.push_back(field);
  return fields;
}

double read_number(const std::string& text, const std::string& column, int line_number) {
  if (text == "nan" || text.empty()) return std::numeric_limits<double>::quiet_NaN();
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size())
    throw InvalidInput("sweep CSV line " + std::to_string(line_number) + ": column " + column +
                       " = " + quoted_text(text) + " is not a number");
  return v;
}

}  // namespace

const std::vector<std::string> kSweepCsvColumns = {
    "parameter", "value", "cells", "kdev", "acut", "cL", "d", "cphi0", "lmin", "seed",
    "realizations", "components", "solver_option", "status", "solver", "stability",
    "C11_mean", "C11_sem", "C12_mean", "C12_sem", "C44_mean", "C44_sem", "eta_mean", "eta_sem",
    "nu_mean", "nu_sem", "E_mean", "E_sem", "A_U_mean", "A_U_sem", "bonds_per_particle",
    "angles_per_particle", "counted_realizations", "wall_s", "message"};

void write_sweep_csv(std::ostream& out, const SweepResult& result) {
  for (size_t c = 0; c < kSweepCsvColumns.size(); ++c) out << (c ? "," : "") << kSweepCsvColumns[c];
  out << "\n";
  for (const auto& p : result.points) {
    const auto& l = p.lattice;
    out << to_string(result.parameter) << "," << shortest_text(p.value) << ","
        << l.cells << "," << shortest_text(l.kdev) << "," << shortest_text(l.a_cut) << ","
        << shortest_text(l.c_L) << "," << shortest_text(l.d) << "," << shortest_text(l.c_phi0)
        << "," << shortest_text(l.L_min) << "," << l.seed << "," << result.realizations << ","
        << to_string(result.components) << "," << to_string(result.solver) << ","
        << to_string(p.status) << "," << p.solver << "," << p.stability;
    const bool stable = p.status == PointStatus::stable;
    for (const auto& name : kStatNames) {
      const Statistic& s = sweep_quantity(p, name);
      if (stable)
        out << "," << number(s.mean) << "," << number(s.sem);
      else
        out << ",,";
    }
    out << "," << number(p.bonds_per_particle.mean) << "," << number(p.angles_per_particle.mean)
        << "," << p.counted_realizations << "," << number(p.wall_seconds) << ","
        << csv_quote(p.message) << "\n";
  }
}

void write_sweep_realizations_csv(std::ostream& out, const SweepResult& result) {
  out << "parameter,value,realization,particles,bonds,angles,C11,C12,C44,eta,nu,E,A_U,solver,"
         "stability\n";
  for (const auto& p : result.points)
    for (const auto& r : p.realizations) {
      const auto& m = r.moduli;
      out << to_string(result.parameter) << "," << shortest_text(p.value) << ","
          << r.index << "," << r.particles << "," << r.bonds << "," << r.angles << ","
          << number(m.C11) << "," << number(m.C12) << "," << number(m.C44) << ","
          << number(m.eta) << "," << number(m.nu) << "," << number(m.E) << "," << number(m.A_U)
          << "," << r.stiffness.diagnostics.solver << "," << to_string(r.stiffness.diagnostics.stability)
          << "\n";
    }
}

namespace {

// One row of a sweep CSV: its fields by column name, read and checked, naming the line.
class SweepRow {
 public:
  SweepRow(const std::vector<std::string>& fields, const std::map<std::string, size_t>& column, int line)
      : fields_(fields), column_(column), line_(line) {}
  const std::string& text(const std::string& name) const { return fields_[column_.at(name)]; }
  double num(const std::string& name) const { return read_number(text(name), name, line_); }
  void refuse(const std::string& what) const {
    throw InvalidInput("sweep CSV line " + std::to_string(line_) + ": " + what);
  }

  // The point of the row, and its swept parameter in *which.
  SweepPoint point(SweepParameter* which) const {
    SweepPoint p;
    if (!from_string(text("parameter"), which))
      refuse("parameter " + quoted_text(text("parameter")) + " is not kdev, cphi0, lmin or acut");
    p.value = num("value");
    p.lattice.cells = static_cast<int>(num("cells"));
    p.lattice.kdev = num("kdev");
    p.lattice.a_cut = num("acut");
    p.lattice.c_L = num("cL");
    p.lattice.d = num("d");
    p.lattice.c_phi0 = num("cphi0");
    p.lattice.L_min = num("lmin");
    p.lattice.seed = std::strtoull(text("seed").c_str(), nullptr, 10);
    const std::string status = text("status");
    if (!from_string(status, &p.status)) refuse("status " + quoted_text(status) + " is not stable, unstable or failed");
    // Texts kept escaped: the summary prints them.
    p.solver = escaped(text("solver"));
    p.stability = escaped(text("stability"));
    p.message = escaped(text("message"));
    auto stat = [&](Statistic& s, const std::string& name) {
      s.mean = num(name + "_mean");
      s.sem = num(name + "_sem");
    };
    stat(p.C11, "C11");
    stat(p.C12, "C12");
    stat(p.C44, "C44");
    stat(p.eta, "eta");
    stat(p.nu, "nu");
    stat(p.E, "E");
    stat(p.A_U, "A_U");
    p.bonds_per_particle.mean = num("bonds_per_particle");
    p.angles_per_particle.mean = num("angles_per_particle");
    p.counted_realizations = static_cast<int>(num("counted_realizations"));
    p.wall_seconds = num("wall_s");
    return p;
  }

 private:
  const std::vector<std::string>& fields_;
  const std::map<std::string, size_t>& column_;
  int line_;
};

}  // namespace

SweepResult read_sweep_csv(std::istream& in) {
  SweepResult result;
  std::string line;
  int line_number = 0;
  std::map<std::string, size_t> column;
  bool first_row = true;
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const auto fields = split_csv(line, line_number);
    if (column.empty()) {
      for (size_t c = 0; c < fields.size(); ++c) column[fields[c]] = c;
      for (const auto& name : kSweepCsvColumns)
        if (!column.count(name))
          throw InvalidInput("sweep CSV line " + std::to_string(line_number) +
                             ": the header lacks the column '" + name + "'");
      continue;
    }
    const SweepRow row(fields, column, line_number);
    if (fields.size() != column.size())
      row.refuse(std::to_string(fields.size()) + " fields, expected " + std::to_string(column.size()));
    SweepParameter which = SweepParameter::kdev;
    SweepPoint p = row.point(&which);
    if (first_row) {
      result.parameter = which;
      result.base = p.lattice;
      result.realizations = static_cast<int>(row.num("realizations"));
      // Anything but the names write_sweep_csv writes reads as the default (all, auto).
      result.components = Components::all;
      result.solver = LinearSolver::automatic;
      from_string(row.text("components"), &result.components);
      from_string(row.text("solver_option"), &result.solver);
      first_row = false;
    } else if (which != result.parameter) {
      row.refuse("a different swept parameter than the first row's");
    }
    result.wall_seconds += p.wall_seconds;
    result.points.push_back(std::move(p));
  }
  if (column.empty()) throw InvalidInput("sweep CSV: the file is empty (no header line)");
  return result;
}

}  // namespace qrl::internal
