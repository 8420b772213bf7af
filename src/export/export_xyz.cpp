// Extended XYZ writer; the format is described in qrl/export.hpp.
#include "qrl/export.hpp"

#include <vector>

#include "export/export_common.hpp"

namespace qrl {

namespace exporting = internal::exporting;

void write_extended_xyz(std::ostream& out, const Network& network, bool coordination) {
  validate(network);
  const Eigen::Vector3d& box = network.box();
  const std::vector<int> bonds = exporting::coordination(network);
  exporting::Writer w(out);
  w.print("{}\n", network.particle_count());
  w.print("Lattice=\"{:.17g} 0 0 0 {:.17g} 0 0 0 {:.17g}\" Origin=\"0 0 0\" "
          "Properties=species:S:1:pos:R:3{} pbc=\"T T T\"\n",
          box.x(), box.y(), box.z(), coordination ? ":coordination:I:1" : "");
  for (int p = 0; p < network.particle_count(); ++p) {
    const Eigen::Vector3d x = exporting::wrapped(network.positions()[static_cast<std::size_t>(p)], box);
    if (coordination)
      w.print("X {:.17g} {:.17g} {:.17g} {}\n", x.x(), x.y(), x.z(), bonds[static_cast<std::size_t>(p)]);
    else
      w.print("X {:.17g} {:.17g} {:.17g}\n", x.x(), x.y(), x.z());
  }
  w.flush();
}

}  // namespace qrl
