#pragma once
// Errors qrl reports. Every message says what was wrong and what is allowed.
//   InvalidInput    - a parameter or file outside its allowed range or format (CLI exit code 2).
//   UnstableLattice - the network is mechanically unstable or floppy: its Hessian is not positive
//                     definite on the non-translational displacements, or C is not (exit code 3).
//   SolverFailure   - a numerical method did not reach its tolerance (exit code 4).
//   OutOfMemory     - an allocation failed (a std::bad_alloc with a message saying which; exit
//                     code 1). A run that cannot fit is refused before it starts as InvalidInput.
#include <new>
#include <stdexcept>
#include <string>
#include <utility>

namespace qrl {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class InvalidInput : public Error {
 public:
  using Error::Error;
};

class UnstableLattice : public Error {
 public:
  using Error::Error;
};

class SolverFailure : public Error {
 public:
  using Error::Error;
};

// A std::bad_alloc, so that whoever handles running out of memory handles this one too.
class OutOfMemory : public std::bad_alloc {
 public:
  explicit OutOfMemory(std::string message) : message_(std::move(message)) {}
  const char* what() const noexcept override { return message_.c_str(); }

 private:
  std::string message_;
};

}  // namespace qrl
