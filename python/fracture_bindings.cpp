// qrl.fracture: quasi-static brittle fracture by sequentially linear analysis (qrl/fracture.hpp),
// its events as numpy arrays.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "arrays.hpp"
#include "bindings.hpp"
#include "interrupt.hpp"
#include "qrl/fracture.hpp"
#include "qrl/network.hpp"

namespace qrl::python {

namespace {

py::dict fracture_dict(const FractureResult& r) {
  py::dict d;
  std::vector<long> bond, i, j, removed, rattlers;
  std::vector<double> load, strain, stress, modulus;
  for (const FractureEvent& e : r.events) {
    bond.push_back(e.bond), i.push_back(e.i), j.push_back(e.j), removed.push_back(e.springs_removed);
    rattlers.push_back(e.rattlers), load.push_back(e.load), strain.push_back(e.strain_m);
    stress.push_back(e.stress_m), modulus.push_back(e.modulus);
  }
  d["bond"] = py::array(py::cast(bond)), d["i"] = py::array(py::cast(i)), d["j"] = py::array(py::cast(j));
  d["load"] = vector_array(load), d["strain_m"] = vector_array(strain);
  d["stress_m"] = vector_array(stress), d["modulus"] = vector_array(modulus);
  d["springs_removed"] = py::array(py::cast(removed)), d["rattlers"] = py::array(py::cast(rattlers));
  d["direction"] = std::vector<double>{r.direction.x(), r.direction.y(), r.direction.z()};
  d["load_kind"] = to_string(r.load), d["route"] = to_string(r.route), d["stop_reason"] = to_string(r.stop_reason);
  d["failed"] = fracture_failed(r.stop_reason);
  d["strength"] = r.strength, d["peak_event"] = r.peak_event, d["strain_at_peak"] = r.strain_at_peak;
  d["initial_C"] = matrix6_array(r.initial_C), d["final_C"] = matrix6_array(r.final_C);
  d["initial_modulus"] = r.initial_modulus, d["final_modulus"] = r.final_modulus;
  d["total_rattlers"] = r.rattlers, d["max_residual"] = r.max_residual;
  d["setup_seconds"] = r.setup_seconds, d["event_seconds"] = r.event_seconds;
  d["wall_seconds"] = r.wall_seconds;
  d["brief_report"] = brief_report(r);
  return d;
}

}  // namespace

void bind_fracture(py::module_& m) {
  m.def(
      "fracture",
      [](const Network& network, const py::object& direction, const std::string& load,
         double break_strain, double stop_fraction, long max_breaks, const std::string& route,
         const std::string& stop_at) {
        FractureOptions o;
        const RealArray m3 = real_array(direction, "direction", {3});
        o.direction = Eigen::Vector3d(m3.at(0), m3.at(1), m3.at(2));
        o.load = option_from<FractureLoad>(load, "load", "'stress', 'strain'");
        o.route = option_from<FractureRoute>(route, "route", "'auto', 'update', 'refactorize'");
        o.stop_rule = option_from<FractureStopRule>(stop_at, "stop_at", "'failure', 'peak'");
        o.break_strain = break_strain, o.stop_fraction = stop_fraction, o.max_breaks = max_breaks;
        std::string why;
        if (!o.is_valid(&why)) throw InvalidInput(why);
        const FractureResult r = interruptible([&](const InterruptCheck& check) {
          o.interrupt = check;
          return quasi_static_fracture(network, o);
        });
        return fracture_dict(r);
      },
      py::arg("network"), py::arg("direction") = std::vector<double>{1.0, 0.0, 0.0},
      py::arg("load") = "stress", py::arg("break_strain") = 1e-3, py::arg("stop_fraction") = 1e-3,
      py::arg("max_breaks") = 1000000, py::arg("route") = "auto",
      py::arg("stop_at") = "failure", R"doc(
Quasi-static brittle fracture by sequentially linear analysis, as qrl-fracture: the network is
loaded along `direction`; the bond whose elongation strain (r - r0)/r0 under the exact relaxed
response first reaches break_strain breaks (compression never breaks a bond; its angle springs
go with it), and so on, until the modulus along m falls below stop_fraction of the initial one.
Releases the GIL; Ctrl-C stops it at the next event.

direction      (3,) load direction m, any nonzero length; default (1, 0, 0)
load           'stress' (uniaxial stress s*m(x)m, default) or 'strain' (uniaxial strain e*m(x)m)
break_strain   critical elongation strain, 0 < eps_c < 1; default 1e-3
stop_fraction  stop when the modulus along m < this * the initial one, 0 < f < 1; default 1e-3
max_breaks     >= 1; default 1000000
route          'auto' (= 'update': rank-one updates) or 'refactorize' (the reference)
stop_at        'failure' (default) or 'peak': also stop once the peak stress is behind (the
               modulus along m below 0.5 of the peak event's and the last 100 events' stresses
               below 0.95 of the peak; stop_reason 'past peak'), as qrl-fracture --stop-at

Returns a dict: per event (arrays) bond, i, j, load (the load factor s or e), strain_m = m.eps.m,
stress_m = m.sigma.m (before the break), modulus (along m, before the break), springs_removed,
rattlers; and strength (max stress_m), peak_event, strain_at_peak, stop_reason, failed (true
only for stop reasons 'modulus' and 'no bond in tension'), initial_C,
final_C, initial_modulus, final_modulus, total_rattlers, max_residual, route, timings, and
brief_report (one line: strength, where and why the run ended, its certificate, route, time).
)doc");
}

}  // namespace qrl::python
