#include "io/fracture_output.hpp"

#include "export/export_common.hpp"

namespace qrl::internal {

void write_fracture_events_csv(std::ostream& out, const FractureResult& result) {
  exporting::Writer w(out);
  w.print("event,bond,i,j,load,strain_m,stress_m,modulus,springs_removed,rattlers,residual,load_error,gap\n");
  for (const FractureEvent& e : result.events)
    w.print("{},{},{},{},{:.17g},{:.17g},{:.17g},{:.17g},{},{},{:.3g},{:.3g},{:.3g}\n", e.event, e.bond, e.i, e.j,
            e.load, e.strain_m, e.stress_m, e.modulus, e.springs_removed, e.rattlers, e.residual,
            e.load_error, e.gap);
}

void write_broken_bonds_vtk(std::ostream& out, const Network& network, const FractureResult& result) {
  exporting::Writer w(out);
  const auto& x = network.positions();
  const size_t lines = result.events.size();
  w.print("# vtk DataFile Version 3.0\n");
  w.print("qrl fracture: {} broken bonds of {}, load along {:.6g} {:.6g} {:.6g}\n", lines,
          network.bonds().size(), result.direction.x(), result.direction.y(), result.direction.z());
  w.print("ASCII\nDATASET POLYDATA\nPOINTS {} double\n", 2 * lines);
  for (const FractureEvent& e : result.events) {
    const Eigen::Vector3d& a = x[static_cast<size_t>(e.i)];
    const Eigen::Vector3d b = a + network.minimum_image(x[static_cast<size_t>(e.j)] - a);
    w.print("{:.17g} {:.17g} {:.17g}\n{:.17g} {:.17g} {:.17g}\n", a.x(), a.y(), a.z(), b.x(), b.y(), b.z());
  }
  w.print("LINES {} {}\n", lines, 3 * lines);
  for (size_t k = 0; k < lines; ++k) w.print("2 {} {}\n", 2 * k, 2 * k + 1);
  if (lines == 0) return;
  w.print("POINT_DATA {}\nSCALARS particle int 1\nLOOKUP_TABLE default\n", 2 * lines);
  for (const FractureEvent& e : result.events) w.print("{}\n{}\n", e.i, e.j);
  w.print("CELL_DATA {}\nSCALARS event int 1\nLOOKUP_TABLE default\n", lines);
  for (const FractureEvent& e : result.events) w.print("{}\n", e.event);
  w.print("SCALARS load double 1\nLOOKUP_TABLE default\n");
  for (const FractureEvent& e : result.events) w.print("{:.17g}\n", e.load);
}

}  // namespace qrl::internal
