// qrl._qrl: the Python bindings of qrl's public API (include/qrl), wrapped by the package
// python/qrl. Everything crosses as numpy arrays, copied once in C++ (no Python loop per spring).
//
// Input arrays are checked here before anything reaches the library, and every problem is a
// qrl.InvalidInput (a ValueError) naming the argument: wrong dimensions or shape, a dtype that
// is not real (bool, complex, object, strings) or, for indices, not integer, a layout that is not
// C-contiguous (a strided view would be read wrongly by a plain copy; np.ascontiguousarray fixes
// it), non-finite values, indices outside [0, n). Then qrl::validate checks the network itself.
//
// A Network is immutable from Python, so the solvers can release the GIL while they read it.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "qrl/elasticity.hpp"
#include "qrl/error.hpp"
#include "qrl/export.hpp"
#include "qrl/lattice.hpp"
#include "qrl/network.hpp"
#include "qrl/network_io.hpp"
#include "qrl/stiffness.hpp"
#include "qrl/version.hpp"

namespace py = pybind11;

namespace {

using RealArray = py::array_t<double, py::array::c_style>;
using IndexArray = py::array_t<std::int64_t, py::array::c_style>;

std::string shape_text(const py::array& a) {
  std::string text = "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) text += (d ? ", " : "") + std::to_string(a.shape(d));
  return text + (a.ndim() == 1 ? ",)" : ")");
}

// `shape`: the expected extents, -1 for any. Returns the array converted to `dtype` (a copy only
// where the dtype differs), C-contiguous.
py::array checked_array(const py::handle& object, const std::string& name,
                        const std::vector<py::ssize_t>& shape, bool integer) {
  py::module_ numpy = py::module_::import("numpy");
  py::array a;
  try {
    a = numpy.attr("asarray")(object);
  } catch (py::error_already_set& e) {
    throw qrl::InvalidInput(name + ": not convertible to an array (" + std::string(e.what()) + ")");
  }
  std::string expected = "(";
  for (std::size_t d = 0; d < shape.size(); ++d)
    expected += (d ? ", " : "") + (shape[d] < 0 ? std::string(d ? "m" : "n") : std::to_string(shape[d]));
  expected += shape.size() == 1 ? ",)" : ")";
  bool shape_ok = a.ndim() == static_cast<py::ssize_t>(shape.size());
  for (std::size_t d = 0; shape_ok && d < shape.size(); ++d)
    shape_ok = shape[d] < 0 || a.shape(static_cast<py::ssize_t>(d)) == shape[d];
  if (!shape_ok)
    throw qrl::InvalidInput(name + ": shape " + shape_text(a) + ", expected " + expected);
  const auto kind = a.dtype().attr("kind").cast<std::string>();
  const auto dtype_name = py::str(a.dtype()).cast<std::string>();
  if (integer ? (kind != "i" && kind != "u")
              : (kind != "f" && kind != "i" && kind != "u") || (kind == "f" && a.itemsize() > 8))
    throw qrl::InvalidInput(name + ": dtype " + dtype_name + ", expected " +
                            (integer ? "an integer dtype (e.g. int64)" : "a real dtype (float64)"));
  if (!(a.flags() & py::array::c_style))
    throw qrl::InvalidInput(name + ": not C-contiguous (pass np.ascontiguousarray(" + name + "))");
  return numpy.attr("asarray")(a, integer ? "int64" : "float64");
}

RealArray real_array(const py::handle& object, const std::string& name,
                     const std::vector<py::ssize_t>& shape) {
  RealArray a = checked_array(object, name, shape, false).cast<RealArray>();
  const double* p = a.data();
  const py::ssize_t columns = a.ndim() == 2 ? a.shape(1) : 1;
  for (py::ssize_t k = 0; k < a.size(); ++k)
    if (!std::isfinite(p[k]))
      throw qrl::InvalidInput(name + "[" + std::to_string(k / columns) +
                              (a.ndim() == 2 ? ", " + std::to_string(k % columns) : std::string()) +
                              "] is " + std::to_string(p[k]) + ", expected a finite number");
  return a;
}

// Indices into n particles: each in [0, n).
IndexArray index_array(const py::handle& object, const std::string& name, py::ssize_t columns,
                       int particles) {
  IndexArray a = checked_array(object, name, {-1, columns}, true).cast<IndexArray>();
  const std::int64_t* p = a.data();
  for (py::ssize_t k = 0; k < a.size(); ++k)
    if (p[k] < 0 || p[k] >= particles)
      throw qrl::InvalidInput(name + "[" + std::to_string(k / columns) + ", " +
                              std::to_string(k % columns) + "] = " + std::to_string(p[k]) +
                              ", expected a particle index in [0, " + std::to_string(particles) + ")");
  return a;
}

// The per-spring values (rest values, stiffnesses): one per row of the index array.
RealArray spring_values(const py::object& object, const std::string& name, py::ssize_t count,
                        const std::string& springs) {
  if (object.is_none())
    throw qrl::InvalidInput(name + " is required with " + springs);
  RealArray a = real_array(object, name, {-1});
  if (a.shape(0) != count)
    throw qrl::InvalidInput(name + ": " + std::to_string(a.shape(0)) + " values for " +
                            std::to_string(count) + " rows of " + springs);
  return a;
}

qrl::Network network_from_arrays(const py::object& positions_in, const py::object& box_in,
                                 const py::object& bonds_in, const py::object& rest_lengths_in,
                                 const py::object& bond_stiffness_in, const py::object& angles_in,
                                 const py::object& rest_angles_in,
                                 const py::object& angle_stiffness_in, bool check) {
  const RealArray box = real_array(box_in, "box", {3});
  const RealArray positions = real_array(positions_in, "positions", {-1, 3});
  if (positions.shape(0) > std::numeric_limits<int>::max())
    throw qrl::InvalidInput("positions: more particles than an int indexes");
  const int n = static_cast<int>(positions.shape(0));
  qrl::Network network(Eigen::Vector3d(box.at(0), box.at(1), box.at(2)));

  IndexArray bonds, angles;
  RealArray rest_lengths, bond_stiffness, rest_angles, angle_stiffness;
  if (!bonds_in.is_none()) {
    bonds = index_array(bonds_in, "bonds", 2, n);
    rest_lengths = spring_values(rest_lengths_in, "rest_lengths", bonds.shape(0), "bonds");
    bond_stiffness = spring_values(bond_stiffness_in, "bond_stiffness", bonds.shape(0), "bonds");
  } else if (!rest_lengths_in.is_none() || !bond_stiffness_in.is_none()) {
    throw qrl::InvalidInput("rest_lengths / bond_stiffness given without bonds");
  }
  if (!angles_in.is_none()) {
    angles = index_array(angles_in, "angles", 3, n);
    rest_angles = spring_values(rest_angles_in, "rest_angles", angles.shape(0), "angles");
    angle_stiffness = spring_values(angle_stiffness_in, "angle_stiffness", angles.shape(0), "angles");
  } else if (!rest_angles_in.is_none() || !angle_stiffness_in.is_none()) {
    throw qrl::InvalidInput("rest_angles / angle_stiffness given without angles");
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
  if (check) qrl::validate(network);
  return network;
}

RealArray positions_array(const qrl::Network& network) {
  RealArray out({static_cast<py::ssize_t>(network.particle_count()), py::ssize_t{3}});
  double* p = out.mutable_data();
  for (const auto& x : network.positions()) {
    p[0] = x.x(), p[1] = x.y(), p[2] = x.z();
    p += 3;
  }
  return out;
}

RealArray box_array(const qrl::Network& network) {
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

IndexArray bond_indices(const qrl::Network& network) {
  IndexArray out({static_cast<py::ssize_t>(network.bonds().size()), py::ssize_t{2}});
  std::int64_t* p = out.mutable_data();
  for (const auto& b : network.bonds()) *p++ = b.i, *p++ = b.j;
  return out;
}

IndexArray angle_indices(const qrl::Network& network) {
  IndexArray out({static_cast<py::ssize_t>(network.angles().size()), py::ssize_t{3}});
  std::int64_t* p = out.mutable_data();
  for (const auto& s : network.angles()) *p++ = s.vertex, *p++ = s.arm1, *p++ = s.arm2;
  return out;
}

py::dict network_arrays(const qrl::Network& network) {
  py::dict d;
  d["positions"] = positions_array(network);
  d["box"] = box_array(network);
  d["bonds"] = bond_indices(network);
  d["rest_lengths"] = spring_field(network.bonds(), &qrl::Bond::rest_length);
  d["bond_stiffness"] = spring_field(network.bonds(), &qrl::Bond::stiffness);
  d["angles"] = angle_indices(network);
  d["rest_angles"] = spring_field(network.angles(), &qrl::AngleSpring::rest_angle);
  d["angle_stiffness"] = spring_field(network.angles(), &qrl::AngleSpring::stiffness);
  return d;
}

RealArray matrix6_array(const qrl::Matrix6d& C) {
  RealArray out({py::ssize_t{6}, py::ssize_t{6}});
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) out.mutable_at(i, j) = C(i, j);
  return out;
}

// A 6×6 C as given, NaN refused (an incomplete C from components="cubic" is analyzed through its
// StiffnessResult, which knows which entries were measured).
qrl::Matrix6d matrix6_from(const py::object& object) {
  const RealArray a = real_array(object, "C", {6, 6});
  qrl::Matrix6d C;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) C(i, j) = a.at(i, j);
  return C;
}

template <class Enum>
Enum option_from(const std::string& text, const char* option, const char* allowed) {
  Enum value{};
  if (!qrl::from_string(text, &value))
    throw qrl::InvalidInput(std::string(option) + " = '" + text + "', expected one of " + allowed);
  return value;
}

template <class Writer>
void write_file(const std::string& path, Writer writer) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw qrl::InvalidInput("cannot open '" + path + "' for writing");
  writer(out);
  out.flush();
  if (!out) throw qrl::InvalidInput("error writing '" + path + "'");
}

}  // namespace

PYBIND11_MODULE(_qrl, m) {
  m.doc() = "qrl: effective elastic stiffness of quasi-random lattices and periodic spring networks "
            "(C++ bindings; see the package qrl).";
  m.attr("__version__") = qrl::kVersion;

  // Errors: qrl.Error (a RuntimeError) is the base of UnstableLattice and SolverFailure;
  // InvalidInput is a ValueError (what Python code expects for a bad argument). Registered base
  // first: pybind11 tries the latest translator first, so the derived classes win.
  static py::exception<qrl::Error> error(m, "Error", PyExc_RuntimeError);
  static py::exception<qrl::InvalidInput> invalid(m, "InvalidInput", PyExc_ValueError);
  static py::exception<qrl::UnstableLattice> unstable(m, "UnstableLattice", error.ptr());
  static py::exception<qrl::SolverFailure> failure(m, "SolverFailure", error.ptr());
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const qrl::InvalidInput& e) {
      invalid(e.what());
    } catch (const qrl::UnstableLattice& e) {
      unstable(e.what());
    } catch (const qrl::SolverFailure& e) {
      failure(e.what());
    } catch (const qrl::Error& e) {
      error(e.what());
    }
  });

  py::class_<qrl::Network>(m, "Network", R"doc(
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
                             [](const qrl::Network& n) { return spring_field(n.bonds(), &qrl::Bond::rest_length); },
                             "(m,) float64 copy (length)")
      .def_property_readonly("bond_stiffness",
                             [](const qrl::Network& n) { return spring_field(n.bonds(), &qrl::Bond::stiffness); },
                             "(m,) float64 copy (energy / length^2)")
      .def_property_readonly("angles", &angle_indices, "(a, 3) int64 copy: vertex, arm1, arm2")
      .def_property_readonly("rest_angles",
                             [](const qrl::Network& n) { return spring_field(n.angles(), &qrl::AngleSpring::rest_angle); },
                             "(a,) float64 copy (radians)")
      .def_property_readonly("angle_stiffness",
                             [](const qrl::Network& n) { return spring_field(n.angles(), &qrl::AngleSpring::stiffness); },
                             "(a,) float64 copy (energy / rad^2)")
      .def_property_readonly("particle_count", &qrl::Network::particle_count)
      .def_property_readonly("bond_count", [](const qrl::Network& n) { return n.bonds().size(); })
      .def_property_readonly("angle_count", [](const qrl::Network& n) { return n.angles().size(); })
      .def_property_readonly("volume", &qrl::Network::volume, "box volume (length^3)")
      .def("validate", [](const qrl::Network& n) { qrl::validate(n); },
           "Raise qrl.InvalidInput naming the first problem of the network (see qrl/network.hpp).")
      .def("__eq__", [](const qrl::Network& a, const qrl::Network& b) { return a == b; }, py::is_operator())
      .def("__ne__", [](const qrl::Network& a, const qrl::Network& b) { return a != b; }, py::is_operator())
      .def("__repr__", [](const qrl::Network& n) {
        std::ostringstream s;
        s << "<qrl.Network: " << n.particle_count() << " particles, " << n.bonds().size() << " bonds, "
          << n.angles().size() << " angle springs, box " << n.box().x() << " x " << n.box().y() << " x "
          << n.box().z() << ">";
        return s.str();
      });

  m.def(
      "quasi_random_network",
      [](int cells, double kdev, py::int_ seed, int realization, double acut, double cphi0,
         double lmin, double cL, double d) {
        qrl::QrlParameters p;
        p.cells = cells, p.kdev = kdev, p.a_cut = acut, p.c_phi0 = cphi0, p.L_min = lmin;
        p.c_L = cL, p.d = d;
        // py::int_ and a check here: a negative seed is an InvalidInput, not a TypeError.
        const unsigned long long s = PyLong_AsUnsignedLongLong(seed.ptr());
        if (PyErr_Occurred()) {
          PyErr_Clear();
          throw qrl::InvalidInput("seed = " + py::str(seed).cast<std::string>() +
                                  ", expected an integer 0 .. 18446744073709551615");
        }
        p.seed = s;
        if (realization < 0)
          throw qrl::InvalidInput("realization = " + std::to_string(realization) + ", expected >= 0");
        qrl::validate(p);
        py::gil_scoped_release release;
        return qrl::make_quasi_random_network(p, realization);
      },
      py::arg("cells") = 20, py::arg("kdev") = 0.67, py::arg("seed") = 1, py::arg("realization") = 0,
      py::arg("acut") = 1.9, py::arg("cphi0") = 0.0, py::arg("lmin") = 1.7, py::arg("cL") = 1.0,
      py::arg("d") = 1.0, R"doc(
A quasi-random lattice (Tsaplin & Kuzkin 2018): FCC sites displaced towards their octahedral
holes, bonds within acut, angle springs on triangles with all sides in (lmin, acut). The same
lattice as `qrl-stiffness --cells ... --seed S` builds for realization r.

cells        FCC cubic cells per box side N (box side N*sqrt(2)*d), N*sqrt(2) >= 2*acut; default 20
kdev         displacement amplitude 1 - d_min/d, 0 <= kdev < 1; default 0.67
seed         random seed, 0 .. 2^64-1; realization r draws from (seed, r); default 1
realization  >= 0; default 0
acut         bond cutoff in units of d, > 0; default 1.9
cphi0        angular stiffness in units of cL*d^2 (0: no angle springs); default 0
lmin         angle-shell lower bound in units of d, 0 <= lmin <= acut; default 1.7
cL           bond stiffness scale (c_ij = cL*d/d_ij), > 0; default 1
d            nearest-neighbour distance (the length unit), > 0; default 1
)doc");

  m.def("read_network", &qrl::read_network_file, py::arg("path"),
        "Read a qrl-network v1 file (validated); qrl.InvalidInput with file:line on any error.");
  m.def(
      "write_network",
      [](const qrl::Network& n, const std::string& path) {
        qrl::validate(n);
        write_file(path, [&](std::ostream& out) { qrl::write_network(out, n); });
      },
      py::arg("network"), py::arg("path"), "Write a network as qrl-network v1 (round-trip precision).");
  m.def(
      "write_lammps_data",
      [](const qrl::Network& n, const std::string& path, double mass) {
        write_file(path, [&](std::ostream& out) { qrl::write_lammps_data(out, n, mass); });
      },
      py::arg("network"), py::arg("path"), py::arg("mass") = 1.0,
      "Write a LAMMPS data file (read_data; bond/angle_style harmonic, K = k/2); see qrl/export.hpp.");
  m.def(
      "write_vtk",
      [](const qrl::Network& n, const std::string& path) {
        write_file(path, [&](std::ostream& out) { qrl::write_vtk(out, n); });
      },
      py::arg("network"), py::arg("path"), "Write legacy VTK POLYDATA (a line per bond); see qrl/export.hpp.");
  m.def(
      "write_extended_xyz",
      [](const qrl::Network& n, const std::string& path, bool coordination) {
        write_file(path, [&](std::ostream& out) { qrl::write_extended_xyz(out, n, coordination); });
      },
      py::arg("network"), py::arg("path"), py::arg("coordination") = true,
      "Write the particles as extended XYZ (OVITO, ASE); see qrl/export.hpp.");

  py::class_<qrl::StiffnessDiagnostics>(m, "StiffnessDiagnostics",
                                        "How C was obtained and how accurate it is (see qrl/stiffness.hpp).")
      .def_readonly("relaxed", &qrl::StiffnessDiagnostics::relaxed, "False when C is the Born term (no relaxation)")
      .def_readonly("solver", &qrl::StiffnessDiagnostics::solver, "'cholmod', 'cg' or 'none'")
      .def_readonly("stability", &qrl::StiffnessDiagnostics::stability,
                    "'cholesky' (proven), 'construction' or 'cg-curvature' (necessary condition only)")
      .def_readonly("residual", &qrl::StiffnessDiagnostics::residual, "||HU - Xi||_F / ||Xi||_F")
      .def_readonly("rcond", &qrl::StiffnessDiagnostics::rcond, "CHOLMOD's reciprocal condition estimate (NaN for CG)")
      .def_readonly("min_eigenvalue_C", &qrl::StiffnessDiagnostics::min_eigenvalue_C, "units of C; NaN if C incomplete")
      .def_readonly("asymmetry", &qrl::StiffnessDiagnostics::asymmetry, "max|C - C^T| before symmetrization")
      .def_readonly("iterations", &qrl::StiffnessDiagnostics::iterations, "CG iterations, all right-hand sides")
      .def_readonly("hessian_nonzeros", &qrl::StiffnessDiagnostics::hessian_nonzeros)
      .def_readonly("factor_nonzeros", &qrl::StiffnessDiagnostics::factor_nonzeros)
      .def_readonly("factor_flops", &qrl::StiffnessDiagnostics::factor_flops)
      .def_readonly("xi_norm", &qrl::StiffnessDiagnostics::xi_norm, "||Xi||_F")
      .def_readonly("error_estimate", &qrl::StiffnessDiagnostics::error_estimate,
                    "estimated max|dC_ij| / max|C_ij| (solver_error + rounding_error)")
      .def_readonly("solver_error", &qrl::StiffnessDiagnostics::solver_error)
      .def_readonly("rounding_error", &qrl::StiffnessDiagnostics::rounding_error)
      .def_readonly("fallback", &qrl::StiffnessDiagnostics::fallback, "why 'auto' left CG for CHOLMOD ('' if not)");

  py::class_<qrl::StiffnessTimings>(m, "StiffnessTimings", "Wall-clock times of a solve, in seconds.")
      .def_readonly("assemble", &qrl::StiffnessTimings::assemble)
      .def_readonly("analyse", &qrl::StiffnessTimings::analyse)
      .def_readonly("factorize", &qrl::StiffnessTimings::factorize)
      .def_readonly("solve", &qrl::StiffnessTimings::solve)
      .def_readonly("born", &qrl::StiffnessTimings::born)
      .def_readonly("total", &qrl::StiffnessTimings::total);

  py::class_<qrl::PaperConstants>(m, "PaperConstants",
                                  "The paper's C11 = C_11, C12 = (C_21 + C_31)/2, C44 = C_66 (units of C).")
      .def_readonly("C11", &qrl::PaperConstants::C11)
      .def_readonly("C12", &qrl::PaperConstants::C12)
      .def_readonly("C44", &qrl::PaperConstants::C44);

  py::class_<qrl::StiffnessResult>(m, "StiffnessResult", "The result of static_stiffness.")
      .def_property_readonly("C", [](const qrl::StiffnessResult& r) { return matrix6_array(r.C); },
                             "(6, 6) float64: C in Voigt order 11 22 33 23 13 12, engineering shear, "
                             "energy per volume in the network's units; NaN where not measured")
      .def_readonly("complete", &qrl::StiffnessResult::complete, "every entry of C measured")
      .def_readonly("paper", &qrl::StiffnessResult::paper)
      .def_readonly("diagnostics", &qrl::StiffnessResult::diagnostics)
      .def_readonly("timings", &qrl::StiffnessResult::timings);

  m.def(
      "static_stiffness",
      [](const qrl::Network& network, const std::string& solver, double cg_tol,
         const std::string& components, const std::string& cg_preconditioner,
         const std::string& ordering, int cg_max_iterations) {
        qrl::StaticOptions options;
        options.solver = option_from<qrl::LinearSolver>(solver, "solver", "'auto', 'cholmod', 'cg'");
        options.components = option_from<qrl::Components>(components, "components", "'all', 'cubic'");
        options.cg_preconditioner = option_from<qrl::CgPreconditioner>(
            cg_preconditioner, "cg_preconditioner", "'two-level', 'block-jacobi', 'jacobi'");
        options.ordering = option_from<qrl::Ordering>(ordering, "ordering", "'metis', 'amd'");
        options.cg_tolerance = cg_tol;
        options.cg_max_iterations = cg_max_iterations;
        std::string why;
        if (!options.is_valid(&why)) throw qrl::InvalidInput(why);
        py::gil_scoped_release release;  // the network is immutable from Python
        return qrl::static_stiffness(network, options);
      },
      py::arg("network"), py::arg("solver") = "auto", py::arg("cg_tol") = 1e-6,
      py::arg("components") = "all", py::arg("cg_preconditioner") = "two-level",
      py::arg("ordering") = "metis", py::arg("cg_max_iterations") = 20000, R"doc(
The relaxed elastic stiffness C of a network at its stress-free reference state (exact linear
response), as `qrl-stiffness --method static`. Releases the GIL while it solves.

solver             'auto' (default; CG except small systems, CHOLMOD where stability needs proof),
                   'cholmod' (sparse Cholesky, the reference) or 'cg'
cg_tol             CG relative residual tolerance in (0, 1); the promised relative error of C is
                   100*cg_tol^2; default 1e-6
components         'all' (default, the full 6x6) or 'cubic' (C_11, C_66 and C_21 + C_31 only)
cg_preconditioner  'two-level' (default), 'block-jacobi', 'jacobi'
ordering           CHOLMOD's fill-reducing ordering: 'metis' (default) or 'amd'
cg_max_iterations  >= 1; default 20000

Returns a StiffnessResult: C (6x6 numpy, units energy/volume of the network), paper, diagnostics,
timings. Raises qrl.InvalidInput (bad options, a network not at rest), qrl.UnstableLattice
(floppy or unstable), qrl.SolverFailure (accuracy not reached).
)doc");

  py::class_<qrl::Moduli>(m, "Moduli", R"doc(
Moduli of a C (units of C; eta, nu, nu_H, A_U dimensionless): the cubic averages C11, C12, C44
with eta, E, nu, and the Voigt/Reuss/Hill averages K_*, G_*, E_H, nu_H and A_U (NaN where C is
incomplete).
)doc")
      .def_readonly("C11", &qrl::Moduli::C11)
      .def_readonly("C12", &qrl::Moduli::C12)
      .def_readonly("C44", &qrl::Moduli::C44)
      .def_readonly("eta", &qrl::Moduli::eta)
      .def_readonly("E", &qrl::Moduli::E)
      .def_readonly("nu", &qrl::Moduli::nu)
      .def_readonly("K_V", &qrl::Moduli::K_V)
      .def_readonly("G_V", &qrl::Moduli::G_V)
      .def_readonly("K_R", &qrl::Moduli::K_R)
      .def_readonly("G_R", &qrl::Moduli::G_R)
      .def_readonly("K_H", &qrl::Moduli::K_H)
      .def_readonly("G_H", &qrl::Moduli::G_H)
      .def_readonly("E_H", &qrl::Moduli::E_H)
      .def_readonly("nu_H", &qrl::Moduli::nu_H)
      .def_readonly("A_U", &qrl::Moduli::A_U)
      .def("as_dict", [](const qrl::Moduli& moduli) {
        py::dict d;
        for (const auto& v : qrl::named_values(moduli)) d[v.name] = v.value;
        return d;
      }, "The moduli by name, in the order of the tools' tables and JSON.");

  m.def("analyze", [](const qrl::StiffnessResult& r) { return qrl::analyze(r); }, py::arg("result"),
        "Moduli of a StiffnessResult (the paper's constants alone when C is incomplete).");
  m.def("analyze", [](const py::object& C) { return qrl::analyze(matrix6_from(C)); }, py::arg("C"),
        "Moduli of a 6x6 C (Voigt order, engineering shear). qrl.UnstableLattice unless C is "
        "positive definite; qrl.InvalidInput for a wrong shape, dtype or a non-finite entry.");
}
