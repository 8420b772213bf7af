#pragma once
// Errors qrl reports. Every message says what was wrong and what is allowed.
//   InvalidInput    - a parameter or file outside its allowed range or format (CLI exit code 2).
//   UnstableLattice - the network is mechanically unstable or floppy: its Hessian is not positive
//                     definite on the non-translational displacements, or C is not (exit code 3).
//   SolverFailure   - a numerical method did not reach its tolerance (exit code 4).
#include <stdexcept>
#include <string>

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

}  // namespace qrl
