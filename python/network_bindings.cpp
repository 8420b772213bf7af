// qrl.Network and everything that makes or writes one: arrays in and out, the generator, the
// network file, the exporters. A Network is immutable from Python, so the solvers can release the
// GIL while they read it.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstdio>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "arrays.hpp"
#include "bindings.hpp"
#include "file_paths.hpp"
#include "interrupt.hpp"
#include "qrl/export.hpp"
#include "qrl/lattice.hpp"
#include "qrl/network.hpp"
#include "qrl/network_io.hpp"

namespace qrl::python {

namespace {

// The per-spring values (rest values, stiffnesses): one per row of the index array.
RealArray spring_values(const py::object& object, const std::string& name, py::ssize_t count,
                        const std::string& springs) {
  if (object.is_none())
    throw InvalidInput(name + " is required with " + springs);
  RealArray a = real_array(object, name, {-1});
  if (a.shape(0) != count)
    throw InvalidInput(name + ": " + std::to_string(a.shape(0)) + " values for " +
                            std::to_string(count) + " rows of " + springs);
  return a;
}
Network network_from_arrays(const py::object& positions_in, const py::object& box_in,
                                 const py::object& bonds_in, const py::object& rest_lengths_in,
                                 const py::object& bond_stiffness_in, const py::object& angles_in,
                                 const py::object& rest_angles_in,
                                 const py::object& angle_stiffness_in, bool check) {
  const RealArray box = real_array(box_in, "box", {3});
  const RealArray positions = real_array(positions_in, "positions", {-1, 3});
  if (positions.shape(0) > std::numeric_limits<int>::max())
    throw InvalidInput("positions: more particles than an int indexes");
  const int n = static_cast<int>(positions.shape(0));
  Network network(Eigen::Vector3d(box.at(0), box.at(1), box.at(2)));

  IndexArray bonds, angles;
  RealArray rest_lengths, bond_stiffness, rest_angles, angle_stiffness;
  if (!bonds_in.is_none()) {
    bonds = index_array(bonds_in, "bonds", 2, n);
    rest_lengths = spring_values(rest_lengths_in, "rest_lengths", bonds.shape(0), "bonds");
    bond_stiffness = spring_values(bond_stiffness_in, "bond_stiffness", bonds.shape(0), "bonds");
  } else if (!rest_lengths_in.is_none() || !bond_stiffness_in.is_none()) {
    throw InvalidInput("rest_lengths / bond_stiffness given without bonds");
  }
  if (!angles_in.is_none()) {
    angles = index_array(angles_in, "angles", 3, n);
    rest_angles = spring_values(rest_angles_in, "rest_angles", angles.shape(0), "angles");
    angle_stiffness = spring_values(angle_stiffness_in, "angle_stiffness", angles.shape(0), "angles");
  } else if (!rest_angles_in.is_none() || !angle_stiffness_in.is_none()) {
    throw InvalidInput("rest_angles / angle_stiffness given without angles");
  }
  const py::ssize_t m = bonds ? bonds.shape(0) : 0, a = angles ? angles.shape(0) : 0;
  network.reserve(static_cast<std::size_t>(n), static_cast<std::size_t>(m), static_cast<std::size_t>(a));
  const double* x = positions.data();
  for (int i = 0; i < n; ++i) network.add_particle(Eigen::Vector3d(x[3 * i], x[3 * i + 1], x[3 * i + 2]));
  for (py::ssize_t b = 0; b < m; ++b)
    network.add_bond(static_cast<int>(bonds.data()[2 * b]), static_cast<int>(bonds.data()[2 * b + 1]),
                     rest_lengths.data()[b], bond_stiffness.data()[b]);
  for (py::ssize_t s = 0; s < a; ++s)
    network.add_angle(static_cast<int>(angles.data()[3 * s]), static_cast<int>(angles.data()[3 * s + 1]),
                      static_cast<int>(angles.data()[3 * s + 2]), rest_angles.data()[s],
                      angle_stiffness.data()[s]);
  if (check) validate(network);
  return network;
}

RealArray positions_array(const Network& network) {
  RealArray out({static_cast<py::ssize_t>(network.particle_count()), py::ssize_t{3}});
  double* p = out.mutable_data();
  for (const auto& x : network.positions()) {
    p[0] = x.x(), p[1] = x.y(), p[2] = x.z();
    p += 3;
  }
  return out;
}

RealArray box_array(const Network& network) {
  RealArray out(py::ssize_t{3});
  for (int d = 0; d < 3; ++d) out.mutable_data()[d] = network.box()[d];
  return out;
}

template <class Spring, class Field>
RealArray spring_field(const std::vector<Spring>& springs, Field field) {
  RealArray out(static_cast<py::ssize_t>(springs.size()));
  double* p = out.mutable_data();
  for (const auto& s : springs) *p++ = s.*field;
  return out;
}

IndexArray bond_indices(const Network& network) {
  IndexArray out({static_cast<py::ssize_t>(network.bonds().size()), py::ssize_t{2}});
  std::int64_t* p = out.mutable_data();
  for (const auto& b : network.bonds()) *p++ = b.i, *p++ = b.j;
  return out;
}

IndexArray angle_indices(const Network& network) {
  IndexArray out({static_cast<py::ssize_t>(network.angles().size()), py::ssize_t{3}});
  std::int64_t* p = out.mutable_data();
  for (const auto& s : network.angles()) *p++ = s.vertex, *p++ = s.arm1, *p++ = s.arm2;
  return out;
}

py::dict network_arrays(const Network& network) {
  py::dict d;
  d["positions"] = positions_array(network);
  d["box"] = box_array(network);
  d["bonds"] = bond_indices(network);
  d["rest_lengths"] = spring_field(network.bonds(), &Bond::rest_length);
  d["bond_stiffness"] = spring_field(network.bonds(), &Bond::stiffness);
  d["angles"] = angle_indices(network);
  d["rest_angles"] = spring_field(network.angles(), &AngleSpring::rest_angle);
  d["angle_stiffness"] = spring_field(network.angles(), &AngleSpring::stiffness);
  return d;
}

}  // namespace

std::uint64_t seed_from(const py::int_& seed) {
  const unsigned long long s = PyLong_AsUnsignedLongLong(seed.ptr());
  if (PyErr_Occurred()) {
    PyErr_Clear();
    throw InvalidInput("seed = " + py::str(py::object(seed)).cast<std::string>() +
                       ", expected an integer 0 .. 18446744073709551615");
  }
  return s;
}

QrlParameters lattice_from(int cells, double kdev, const py::int_& seed, double acut, double cphi0,
                           std::optional<double> lmin, double cL, double d) {
  QrlParameters p;
  p.cells = cells, p.kdev = kdev, p.a_cut = acut, p.c_phi0 = cphi0;
  p.L_min = lmin ? *lmin : default_lmin(acut, cphi0 != 0.0);
  p.c_L = cL, p.d = d;
  p.seed = seed_from(seed);
  validate(p);
  return p;
}

namespace {

std::string default_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

const std::string kLatticeArgsDoc = [] {
  const QrlParameters p;
  std::ostringstream doc;
  doc << "cells              FCC cubic cells per box side N (box side N*sqrt(2)*d), N*sqrt(2) >= 2*acut; default "
      << p.cells << "\n"
      << "kdev               displacement amplitude 1 - d_min/d, " << allowed::kdev.text << "; default "
      << default_text(p.kdev) << "\n"
      << "seed               random seed, 0 .. 2^64-1; realization r draws from (seed, r); default " << p.seed << "\n"
      << "acut               bond cutoff in units of d, " << allowed::a_cut.text << "; default " << default_text(p.a_cut)
      << "\n"
      << "cphi0              angular stiffness in units of cL*d^2 (0: no angle springs), " << allowed::c_phi0.text
      << "; default " << default_text(p.c_phi0) << "\n"
      << "lmin               angle-shell lower bound in units of d, " << allowed::L_min.text << "; default "
      << default_text(p.L_min) << "\n"
      << "                   (without angle springs: acut where that is smaller)\n"
      << "cL                 bond stiffness scale (c_ij = cL*d/d_ij), " << allowed::c_L.text << "; default "
      << default_text(p.c_L) << "\n"
      << "d                  nearest-neighbour distance (the length unit), " << allowed::d.text << "; default "
      << default_text(p.d) << "\n";
  return doc.str();
}();

namespace {

void bind_network_class(py::module_& m) {
  py::class_<Network>(m, "Network", R"doc(
A periodic spring network: an orthogonal periodic box with its origin at 0, particles, linear
springs (bonds) and angular springs. Immutable; build one from arrays, generate one with
quasi_random_network, or read one with read_network.

Energies (units are the caller's):
  bond  (i, j, r0, k):              1/2 k (r - r0)^2, r the minimum-image distance
  angle (i, j, k, theta0, kphi):    1/2 kphi (theta - theta0)^2, theta at vertex i (radians)
)doc")
      .def(py::init(&network_from_arrays), py::arg("positions"), py::arg("box"),
           py::arg("bonds") = py::none(), py::arg("rest_lengths") = py::none(),
           py::arg("bond_stiffness") = py::none(), py::arg("angles") = py::none(),
           py::arg("rest_angles") = py::none(), py::arg("angle_stiffness") = py::none(),
           py::arg("validate") = true, R"doc(
Network(positions, box, bonds=None, rest_lengths=None, bond_stiffness=None,
        angles=None, rest_angles=None, angle_stiffness=None, validate=True)

positions        (n, 3) real: particle positions (length); outside [0, L) is fine
box              (3,) real: side lengths of the periodic box (length), > 0
bonds            (m, 2) integer: particle indices i, j (0-based)
rest_lengths     (m,) real: r0 (length), > 0
bond_stiffness   (m,) real: k (energy / length^2)
angles           (a, 3) integer: vertex, arm1, arm2 (0-based)
rest_angles      (a,) real: theta0 in radians, inside (0, pi)
angle_stiffness  (a,) real: kphi (energy / rad^2), either sign
validate         run qrl's network checks (as every solver does anyway)

Arrays must be C-contiguous with a real (indices: integer) dtype and finite values; anything
else raises qrl.InvalidInput, as does a network failing the checks.
)doc")
      .def("to_arrays", &network_arrays,
           "The network as a dict of numpy arrays (copies), keyed as Network()'s arguments: "
           "Network(**net.to_arrays()) == net.")
      .def_property_readonly("positions", &positions_array, "(n, 3) float64 copy (length)")
      .def_property_readonly("box", &box_array, "(3,) float64 copy: box side lengths (length)")
      .def_property_readonly("bonds", &bond_indices, "(m, 2) int64 copy: i, j")
      .def_property_readonly("rest_lengths",
                             [](const Network& n) { return spring_field(n.bonds(), &Bond::rest_length); },
                             "(m,) float64 copy (length)")
      .def_property_readonly("bond_stiffness",
                             [](const Network& n) { return spring_field(n.bonds(), &Bond::stiffness); },
                             "(m,) float64 copy (energy / length^2)")
      .def_property_readonly("angles", &angle_indices, "(a, 3) int64 copy: vertex, arm1, arm2")
      .def_property_readonly("rest_angles",
                             [](const Network& n) { return spring_field(n.angles(), &AngleSpring::rest_angle); },
                             "(a,) float64 copy (radians)")
      .def_property_readonly("angle_stiffness",
                             [](const Network& n) { return spring_field(n.angles(), &AngleSpring::stiffness); },
                             "(a,) float64 copy (energy / rad^2)")
      .def_property_readonly("particle_count", &Network::particle_count)
      .def_property_readonly("bond_count", [](const Network& n) { return n.bonds().size(); })
      .def_property_readonly("angle_count", [](const Network& n) { return n.angles().size(); })
      .def_property_readonly("volume", &Network::volume, "box volume (length^3)")
      .def("validate", [](const Network& n) { validate(n); },
           "Raise qrl.InvalidInput naming the first problem of the network (see qrl/network.hpp).")
      .def("__eq__", [](const Network& a, const Network& b) { return a == b; }, py::is_operator())
      .def("__ne__", [](const Network& a, const Network& b) { return a != b; }, py::is_operator())
      .def("__repr__", [](const Network& n) {
        std::ostringstream s;
        s << "<qrl.Network: " << n.particle_count() << " particles, " << n.bonds().size() << " bonds, "
          << n.angles().size() << " angle springs, box " << n.box().x() << " x " << n.box().y() << " x "
          << n.box().z() << ">";
        return s.str();
      });

}

void bind_network_functions(py::module_& m) {
  m.def(
      "quasi_random_network",
      [](int cells, double kdev, const py::int_& seed, int realization, double acut, double cphi0,
         std::optional<double> lmin, double cL, double d) {
        const QrlParameters p = lattice_from(cells, kdev, seed, acut, cphi0, lmin, cL, d);
        if (realization < 0)
          throw InvalidInput("realization = " + std::to_string(realization) + ", expected >= 0");
        return interruptible([&](const InterruptCheck& check) {
          return make_quasi_random_network(p, realization, check);
        });
      },
      py::arg("cells") = QrlParameters{}.cells, py::arg("kdev") = QrlParameters{}.kdev,
      py::arg("seed") = QrlParameters{}.seed, py::arg("realization") = 0, py::arg("acut") = QrlParameters{}.a_cut,
      py::arg("cphi0") = QrlParameters{}.c_phi0, py::arg("lmin") = py::none(), py::arg("cL") = QrlParameters{}.c_L,
      py::arg("d") = QrlParameters{}.d,
      (std::string(R"doc(
A quasi-random lattice (Tsaplin & Kuzkin 2018): FCC sites displaced towards their octahedral
holes, bonds within acut, angle springs on triangles with all sides in (lmin, acut). The same
lattice as `qrl-stiffness --cells ... --seed S` builds for realization r.
Releases the GIL; Ctrl-C stops it.

realization        >= 0; default 0
)doc") + kLatticeArgsDoc).c_str());

  m.def("read_network", [](const py::object& path) { return read_network_at(file_path(path)); },
        py::arg("path"),
        "Read a qrl-network v1 file (validated); qrl.InvalidInput with file:line for its content, "
        "OSError (FileNotFoundError, ...) when it cannot be read. path: str, bytes or os.PathLike.");
  m.def(
      "write_network",
      [](const Network& n, const py::object& path) {
        validate(n);
        write_file(file_path(path), [&](std::ostream& out) { write_network(out, n); });
      },
      py::arg("network"), py::arg("path"), "Write a network as qrl-network v1 (round-trip precision).");
  m.def(
      "write_lammps_data",
      [](const Network& n, const py::object& path, double mass) {
        write_file(file_path(path), [&](std::ostream& out) { write_lammps_data(out, n, mass); });
      },
      py::arg("network"), py::arg("path"), py::arg("mass") = 1.0,
      "Write a LAMMPS data file (read_data; bond/angle_style harmonic, K = k/2); see qrl/export.hpp.");
  m.def(
      "write_vtk",
      [](const Network& n, const py::object& path) {
        write_file(file_path(path), [&](std::ostream& out) { write_vtk(out, n); });
      },
      py::arg("network"), py::arg("path"), "Write legacy VTK POLYDATA (a line per bond); see qrl/export.hpp.");
  m.def(
      "write_extended_xyz",
      [](const Network& n, const py::object& path, bool coordination) {
        write_file(file_path(path), [&](std::ostream& out) { write_extended_xyz(out, n, coordination); });
      },
      py::arg("network"), py::arg("path"), py::arg("coordination") = true,
      "Write the particles as extended XYZ (OVITO, ASE); see qrl/export.hpp.");
}

}  // namespace

void bind_network(py::module_& m) {
  bind_network_class(m);
  bind_network_functions(m);
}

}  // namespace qrl::python
