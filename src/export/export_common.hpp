#pragma once
// Shared by the export writers (export_lammps.cpp, export_xyz.cpp, export_vtk.cpp).
#include <fmt/format.h>

#include <Eigen/Core>
#include <cmath>
#include <iterator>
#include <ostream>
#include <vector>

#include "qrl/network.hpp"

namespace qrl::internal::exporting {

// Formatted text collected in memory and handed to the stream in large pieces (a lattice of 10⁵
// particles is a few 10⁶ lines). The stream's failure is checked once at the end: the writers
// run inside write_file_atomically, which checks the stream again before renaming.
class Writer {
 public:
  explicit Writer(std::ostream& out) : out_(out) {}
  ~Writer() { flush(); }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  template <class... Args>
  void print(fmt::format_string<Args...> format, Args&&... args) {
    fmt::format_to(std::back_inserter(buffer_), format, std::forward<Args>(args)...);
    if (buffer_.size() > (1u << 20)) flush();
  }
  void flush() {
    out_.write(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
    buffer_.clear();
  }

 private:
  std::ostream& out_;
  fmt::memory_buffer buffer_;
};

// x wrapped into [0, L) per component; a coordinate already there is returned unchanged.
inline Eigen::Vector3d wrapped(const Eigen::Vector3d& x, const Eigen::Vector3d& box) {
  Eigen::Vector3d y = x;
  for (int c = 0; c < 3; ++c) {
    if (y[c] >= 0.0 && y[c] < box[c]) continue;
    y[c] -= box[c] * std::floor(y[c] / box[c]);
    if (y[c] >= box[c] || y[c] < 0.0) y[c] = 0.0;  // rounding of a value just below 0
  }
  return y;
}

// Bonds per particle.
inline std::vector<int> coordination(const Network& network) {
  std::vector<int> count(static_cast<std::size_t>(network.particle_count()), 0);
  for (const Bond& b : network.bonds()) {
    ++count[static_cast<std::size_t>(b.i)];
    ++count[static_cast<std::size_t>(b.j)];
  }
  return count;
}

}  // namespace qrl::internal::exporting
