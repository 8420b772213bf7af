#pragma once
// Conversions between numpy arrays and qrl's types, shared by the binding files of qrl._qrl.
//
// Input arrays are checked here before anything reaches the library, and every problem is a
// qrl.InvalidInput (a ValueError) naming the argument: wrong dimensions or shape, a dtype that
// is not real (bool, complex, object, strings) or, for indices, not integer, a layout that is not
// C-contiguous (a strided view would be read wrongly by a plain copy; np.ascontiguousarray fixes
// it), non-finite values, indices outside [0, n).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstdint>
#include <utility>
#include <string>
#include <vector>

#include "qrl/elasticity.hpp"
#include "qrl/error.hpp"

namespace qrl::python {

namespace py = pybind11;

using RealArray = py::array_t<double, py::array::c_style>;
using IndexArray = py::array_t<std::int64_t, py::array::c_style>;

// `shape`: the expected extents, -1 for any. Finite values only.
RealArray real_array(const py::handle& object, const std::string& name,
                     const std::vector<py::ssize_t>& shape);
// (rows, columns) indices, each in [0, particles).
IndexArray index_array(const py::handle& object, const std::string& name, py::ssize_t columns,
                       int particles);

RealArray matrix6_array(const Matrix6d& C);
RealArray vector6_array(const Vector6d& v);
RealArray vector_array(const std::vector<double>& values);
// A 6×6 C as given, NaN refused.
Matrix6d matrix6_from(const py::object& object, const std::string& name = "C");

// An option's value from its name: `Enum` has qrl::from_string, or the table is given.
template <class Enum>
Enum option_from(const std::string& text, const char* option, const char* allowed) {
  Enum value{};
  if (!from_string(text, &value))
    throw InvalidInput(std::string(option) + " = '" + text + "', expected one of " + allowed);
  return value;
}

// For enums without qrl::from_string: the value named `text` in `table`.
template <class Enum>
Enum choice_from(const std::string& text, const char* option,
                 const std::vector<std::pair<const char*, Enum>>& table) {
  std::string allowed;
  for (const auto& [name, value] : table) {
    if (text == name) return value;
    allowed += (allowed.empty() ? "'" : ", '") + std::string(name) + "'";
  }
  throw InvalidInput(std::string(option) + " = '" + text + "', expected one of " + allowed);
}

// A Statistic as {"mean": .., "std": .., "sem": ..}.
py::dict statistic_dict(const Statistic& s);

}  // namespace qrl::python
