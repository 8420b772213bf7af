// Conversions between numpy arrays and qrl's types (see arrays.hpp).
#include "arrays.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace qrl::python {

namespace {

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
    throw InvalidInput(name + ": not convertible to an array (" + std::string(e.what()) + ")");
  }
  std::string expected = "(";
  for (std::size_t d = 0; d < shape.size(); ++d)
    expected += (d ? ", " : "") + (shape[d] < 0 ? std::string(d ? "m" : "n") : std::to_string(shape[d]));
  expected += shape.size() == 1 ? ",)" : ")";
  bool shape_ok = a.ndim() == static_cast<py::ssize_t>(shape.size());
  for (std::size_t d = 0; shape_ok && d < shape.size(); ++d)
    shape_ok = shape[d] < 0 || a.shape(static_cast<py::ssize_t>(d)) == shape[d];
  if (!shape_ok)
    throw InvalidInput(name + ": shape " + shape_text(a) + ", expected " + expected);
  const auto kind = a.dtype().attr("kind").cast<std::string>();
  const auto dtype_name = py::str(a.dtype()).cast<std::string>();
  if (integer ? (kind != "i" && kind != "u")
              : (kind != "f" && kind != "i" && kind != "u") || (kind == "f" && a.itemsize() > 8))
    throw InvalidInput(name + ": dtype " + dtype_name + ", expected " +
                            (integer ? "an integer dtype (e.g. int64)" : "a real dtype (float64)"));
  if (!(a.flags() & py::array::c_style))
    throw InvalidInput(name + ": not C-contiguous (pass np.ascontiguousarray(" + name + "))");
  return numpy.attr("asarray")(a, integer ? "int64" : "float64");
}

}  // namespace

RealArray real_array(const py::handle& object, const std::string& name,
                     const std::vector<py::ssize_t>& shape) {
  RealArray a = checked_array(object, name, shape, false).cast<RealArray>();
  const double* p = a.data();
  const py::ssize_t columns = a.ndim() == 2 ? a.shape(1) : 1;
  for (py::ssize_t k = 0; k < a.size(); ++k)
    if (!std::isfinite(p[k]))
      throw InvalidInput(name + "[" + std::to_string(k / columns) +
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
      throw InvalidInput(name + "[" + std::to_string(k / columns) + ", " +
                              std::to_string(k % columns) + "] = " + std::to_string(p[k]) +
                              ", expected a particle index in [0, " + std::to_string(particles) + ")");
  return a;
}

RealArray matrix6_array(const Matrix6d& C) {
  RealArray out({py::ssize_t{6}, py::ssize_t{6}});
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) out.mutable_at(i, j) = C(i, j);
  return out;
}

Matrix6d matrix6_from(const py::object& object, const std::string& name) {
  const RealArray a = real_array(object, name, {6, 6});
  Matrix6d C;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) C(i, j) = a.at(i, j);
  return C;
}

RealArray vector6_array(const Vector6d& v) {
  RealArray out(py::ssize_t{6});
  for (int i = 0; i < 6; ++i) out.mutable_data()[i] = v(i);
  return out;
}

RealArray vector_array(const std::vector<double>& values) {
  RealArray out(static_cast<py::ssize_t>(values.size()));
  std::copy(values.begin(), values.end(), out.mutable_data());
  return out;
}

py::dict statistic_dict(const Statistic& s) {
  py::dict d;
  d["mean"] = s.mean, d["std"] = s.std, d["sem"] = s.sem;
  return d;
}

}  // namespace qrl::python
