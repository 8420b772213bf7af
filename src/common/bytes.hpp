#pragma once
// Plain values to bytes and back, for results that travel between MPI ranks of the same build
// (parallel/ranks.hpp): native byte order and widths, no versioning, bits kept exactly.
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace qrl::internal {

class ByteWriter {
 public:
  template <class T>
  void put(const T& value) {
    static_assert(std::is_arithmetic_v<T> || std::is_enum_v<T>, "plain values only");
    bytes_.append(reinterpret_cast<const char*>(&value), sizeof value);
  }
  void put(const std::string& text) {
    put(static_cast<unsigned long long>(text.size()));
    bytes_.append(text);
  }
  void put(const char* text) = delete;  // a string literal would otherwise go as a bool
  void put_doubles(const double* values, size_t count) {
    bytes_.append(reinterpret_cast<const char*>(values), count * sizeof(double));
  }
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

class ByteReader {
 public:
  explicit ByteReader(const std::string& bytes) : bytes_(bytes) {}
  template <class T>
  void get(T& value) {
    static_assert(std::is_arithmetic_v<T> || std::is_enum_v<T>, "plain values only");
    take(&value, sizeof value);
  }
  void get(std::string& text) {
    unsigned long long size = 0;
    get(size);
    if (size > bytes_.size() - at_) throw std::runtime_error("ByteReader: a string runs past the end");
    text.assign(bytes_, at_, static_cast<size_t>(size));
    at_ += static_cast<size_t>(size);
  }
  void get_doubles(double* values, size_t count) { take(values, count * sizeof(double)); }
  bool at_end() const { return at_ == bytes_.size(); }

 private:
  void take(void* out, size_t size) {
    if (size > bytes_.size() - at_) throw std::runtime_error("ByteReader: read past the end");
    std::memcpy(out, bytes_.data() + at_, size);
    at_ += size;
  }
  const std::string& bytes_;
  size_t at_ = 0;
};

}  // namespace qrl::internal
