#pragma once
// Errors qrl reports. Every message says what was wrong and what is allowed.
//   InvalidInput    - a parameter or file outside its allowed range or format (CLI exit code 2).
//   UnstableLattice - the network is mechanically unstable or floppy: its Hessian is not positive
//                     definite on the non-translational displacements, or C is not (exit code 3).
//   SolverFailure   - a numerical method did not reach its tolerance (exit code 4).
//   Interrupted     - the caller's interrupt check (InterruptCheck below) asked a computation to
//                     stop; there is no result. The tools never set one (Ctrl-C ends them as a
//                     signal does); the Python module does, for Ctrl-C (KeyboardInterrupt).
//   OutOfMemory     - an allocation failed (a std::bad_alloc with a message saying which; exit
//                     code 1). A run that cannot fit is refused before it starts as InvalidInput.
#include <functional>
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

class Interrupted : public Error {
 public:
  using Error::Error;
};

// Polled between the steps of the long computations (CG iterations, dynamic relaxation steps,
// minimiser iterations, realizations; a CHOLMOD factorisation runs to its end): returning true
// stops the computation with qrl::Interrupted. It may be called often (every CG iteration) and,
// in an ensemble, from several threads at once, so it must be cheap and thread-safe. Empty: the
// computation is never interrupted.
using InterruptCheck = std::function<bool()>;

// A std::bad_alloc, so that whoever handles running out of memory handles this one too.
class OutOfMemory : public std::bad_alloc {
 public:
  explicit OutOfMemory(std::string message) : message_(std::move(message)) {}
  const char* what() const noexcept override { return message_.c_str(); }

 private:
  std::string message_;
};

}  // namespace qrl
