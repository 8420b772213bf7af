#pragma once
// A network as a legacy VTK file (ASCII POLYDATA; ParaView, VisIt, OVITO):
//   POINTS  the N particles (point i = particle i), then one extra point per bond that crosses
//           the periodic boundary: the periodic image of its second particle j, at
//           x_i + minimum_image(x_j − x_i) (outside the box).
//   LINES   one line per bond, in the network's order: i → j, or i → j's image point for a bond
//           that crosses the boundary. So every line has the bond's current length, and nothing is
//           skipped; the image points stick out of the box by less than one bond length.
//   POINT_DATA  `particle` (the particle index, that of j for an image point) and `image`
//               (0 for a particle, 1 for an image point: threshold it away to see only particles)
//               and `coordination` (bonds per particle, of j for an image point).
//   CELL_DATA   `rest_length` and `stiffness` of each bond.
// Coordinates as in the network (not wrapped), with round-trip precision (%.17g).
#include <iosfwd>

#include "qrl/network.hpp"

namespace qrl::internal {

struct VtkExportCounts {
  int points = 0;        // particles + image points
  int image_points = 0;  // bonds that cross the boundary
};

// Throws qrl::InvalidInput if the network fails qrl::validate.
VtkExportCounts write_vtk(std::ostream& out, const Network& network);

}  // namespace qrl::internal
