// Legacy VTK POLYDATA writer; the layout (image points for bonds across the boundary) is
// described in qrl/export.hpp.
#include "qrl/export.hpp"

#include <vector>

#include "export/export_common.hpp"

namespace qrl {

namespace exporting = internal::exporting;

VtkExportCounts write_vtk(std::ostream& out, const Network& network) {
  validate(network);
  const auto& x = network.positions();
  const int n = network.particle_count();
  // A bond crosses the boundary when its minimum image is not the plain difference.
  std::vector<Eigen::Vector3d> images;  // image points, after the particles
  std::vector<int> image_of;            // the particle each image point is an image of
  std::vector<int> end;                 // second point of each line
  end.reserve(network.bonds().size());
  for (const Bond& b : network.bonds()) {
    const Eigen::Vector3d plain = x[static_cast<std::size_t>(b.j)] - x[static_cast<std::size_t>(b.i)];
    const Eigen::Vector3d image = network.minimum_image(plain);
    if (image == plain) {
      end.push_back(b.j);
    } else {
      end.push_back(n + static_cast<int>(images.size()));
      images.push_back(x[static_cast<std::size_t>(b.i)] + image);
      image_of.push_back(b.j);
    }
  }
  const int points = n + static_cast<int>(images.size());
  const std::vector<int> bonds = exporting::coordination(network);

  exporting::Writer w(out);
  w.print("# vtk DataFile Version 3.0\n");
  w.print("qrl network: {} particles, {} bonds ({} across the periodic boundary, drawn to image "
          "points), box {:.17g} {:.17g} {:.17g}\n",
          n, network.bonds().size(), images.size(), network.box().x(), network.box().y(),
          network.box().z());
  w.print("ASCII\nDATASET POLYDATA\nPOINTS {} double\n", points);
  for (const auto& p : x) w.print("{:.17g} {:.17g} {:.17g}\n", p.x(), p.y(), p.z());
  for (const auto& p : images) w.print("{:.17g} {:.17g} {:.17g}\n", p.x(), p.y(), p.z());
  w.print("LINES {} {}\n", network.bonds().size(), 3 * network.bonds().size());
  for (std::size_t b = 0; b < network.bonds().size(); ++b)
    w.print("2 {} {}\n", network.bonds()[b].i, end[b]);

  w.print("POINT_DATA {}\nSCALARS particle int 1\nLOOKUP_TABLE default\n", points);
  for (int p = 0; p < n; ++p) w.print("{}\n", p);
  for (int p : image_of) w.print("{}\n", p);
  w.print("SCALARS image int 1\nLOOKUP_TABLE default\n");
  for (int p = 0; p < points; ++p) w.print("{}\n", p < n ? 0 : 1);
  w.print("SCALARS coordination int 1\nLOOKUP_TABLE default\n");
  for (int p = 0; p < n; ++p) w.print("{}\n", bonds[static_cast<std::size_t>(p)]);
  for (int p : image_of) w.print("{}\n", bonds[static_cast<std::size_t>(p)]);

  if (!network.bonds().empty()) {
    w.print("CELL_DATA {}\nSCALARS rest_length double 1\nLOOKUP_TABLE default\n", network.bonds().size());
    for (const Bond& b : network.bonds()) w.print("{:.17g}\n", b.rest_length);
    w.print("SCALARS stiffness double 1\nLOOKUP_TABLE default\n");
    for (const Bond& b : network.bonds()) w.print("{:.17g}\n", b.stiffness);
  }
  w.flush();
  return {points, static_cast<int>(images.size())};
}

}  // namespace qrl
