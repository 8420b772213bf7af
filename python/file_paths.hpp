#pragma once
// The module's file arguments, taken as Python's own open() takes them: str, bytes or any
// os.PathLike (os.fspath; anything else is its TypeError), encoded as os.fsencode does. A NUL
// byte inside is a ValueError, as open() raises: the C path would end there and name another
// file. A file that cannot be opened, read or written is an OSError built from errno, so Python
// picks its subclass (FileNotFoundError, PermissionError, IsADirectoryError, ...), with the path
// as its filename; qrl.InvalidInput stays for what a file holds.
#include <pybind11/pybind11.h>

#include <cerrno>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <sstream>
#include <string>
#include <system_error>

#include "qrl/error.hpp"
#include "qrl/network.hpp"
#include "qrl/network_io.hpp"

namespace qrl::python {

namespace py = pybind11;

struct FilePath {
  py::object given;    // os.fspath(path): the str or bytes an OSError names as its filename
  std::string native;  // the bytes the system calls get
};

inline FilePath file_path(const py::handle& path) {
  const py::module_ os = py::module_::import("os");
  FilePath p;
  p.given = os.attr("fspath")(path);
  p.native = py::bytes(os.attr("fsencode")(p.given));
  if (p.native.find('\0') != std::string::npos) throw py::value_error("embedded null byte");
  return p;
}

// The OSError of `error` (an errno value; EIO when the failing call left none) for `path`.
[[noreturn]] inline void raise_os_error(int error, const FilePath& path) {
  errno = error != 0 ? error : EIO;
  PyErr_SetFromErrnoWithFilenameObject(PyExc_OSError, path.given.ptr());
  throw py::error_already_set();
}

// A qrl-network v1 file, read and validated (qrl.InvalidInput with file:line for its content).
inline Network read_network_at(const FilePath& path) {
  std::ifstream in(path.native);
  if (!in) raise_os_error(errno, path);
  // A directory opens like a file on Linux and fails only at the first read.
  std::error_code ignored;
  if (std::filesystem::is_directory(path.native, ignored)) raise_os_error(EISDIR, path);
  return read_network(in, path.native);
}

// Writes a file through `writer(std::ostream&)`. The text is made in memory first, so a writer
// that refuses its input (qrl.InvalidInput, e.g. a mass <= 0) leaves an existing file as it was;
// only then is the file opened. A failed open, write or close is the OSError of that failure.
template <class Writer>
void write_file(const FilePath& path, Writer writer) {
  std::ostringstream text;
  writer(text);
  std::ofstream out(path.native, std::ios::binary);
  if (!out) raise_os_error(errno, path);
  const std::string bytes = text.str();
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) raise_os_error(errno, path);
}

}  // namespace qrl::python
