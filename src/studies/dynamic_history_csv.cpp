#include "studies/dynamic_history_csv.hpp"

#include <fmt/format.h>

#include <ostream>

namespace qrl::internal {

void write_dynamic_history_csv(std::ostream& out, const CrossCheck& check) {
  out << "realization,voigt,strain,step,time,wall_s,s11,s22,s33,s23,s13,s12,"
         "C1J,C2J,C3J,C4J,C5J,C6J,relative_change\n";
  for (size_t k = 0; k < check.history.size(); ++k) {
    const auto& c = check.history[k];
    out << fmt::format("{},{},{:.17g},{},{:.17g},{:.6f}", check.history_realization[k], c.voigt + 1,
                       c.strain, c.step, c.time, c.wall_seconds);
    for (int i = 0; i < 6; ++i) out << fmt::format(",{:.17g}", c.stress(i));
    for (int i = 0; i < 6; ++i) out << fmt::format(",{:.17g}", c.column(i));
    out << fmt::format(",{:.6g}\n", c.relative_change);
  }
}

}  // namespace qrl::internal
