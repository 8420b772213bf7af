#pragma once
// Ctrl-C during a long solve called from Python: a qrl::InterruptCheck (qrl/error.hpp) that
// turns a pending SIGINT into Python's KeyboardInterrupt.
//
// Python's C-level SIGINT handler only records the signal; the Python-level handler (which raises
// KeyboardInterrupt) runs when the main thread, holding the GIL, calls PyErr_CheckSignals. The
// solvers run with the GIL released, so the check does that itself: on the thread that called
// into qrl (the only one that can see a signal) it takes the GIL at most every kPollInterval and
// calls PyErr_CheckSignals; an exception raised there is fetched and kept, and a flag read by
// every other thread (ensemble workers, which only read it) stops them too. The library then
// throws qrl::Interrupted, and `interruptible` restores the kept exception in its place.
#include <pybind11/pybind11.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <utility>

#include "qrl/error.hpp"

namespace qrl::python {

namespace py = pybind11;

class PythonInterrupt {
 public:
  // 50 ms: well below what a person notices, and a GIL round trip (~µs) that often costs nothing.
  static constexpr std::chrono::milliseconds kPollInterval{50};

  PythonInterrupt() : caller_(std::this_thread::get_id()) {}
  PythonInterrupt(const PythonInterrupt&) = delete;
  PythonInterrupt& operator=(const PythonInterrupt&) = delete;
  ~PythonInterrupt() {
    if (type_ != nullptr) {  // raised but not restored (another error won): drop it
      py::gil_scoped_acquire gil;
      Py_XDECREF(type_), Py_XDECREF(value_), Py_XDECREF(traceback_);
    }
  }

  InterruptCheck check() {
    return [this] { return poll(); };
  }

  // With the GIL held, after the library threw qrl::Interrupted: raises the kept Python exception.
  void rethrow_if_raised() {
    if (type_ == nullptr) return;
    PyErr_Restore(type_, value_, traceback_);
    type_ = value_ = traceback_ = nullptr;
    throw py::error_already_set();
  }

 private:
  bool poll() {
    if (raised_.load(std::memory_order_relaxed)) return true;
    if (std::this_thread::get_id() != caller_) return false;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_poll_ < kPollInterval) return false;
    last_poll_ = now;
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) {
      PyErr_Fetch(&type_, &value_, &traceback_);
      raised_.store(true, std::memory_order_relaxed);
    }
    return raised_.load(std::memory_order_relaxed);
  }

  std::thread::id caller_;
  std::chrono::steady_clock::time_point last_poll_{};
  std::atomic<bool> raised_{false};
  PyObject* type_ = nullptr;
  PyObject* value_ = nullptr;
  PyObject* traceback_ = nullptr;
};

// Runs `solve(check)` with the GIL released and Ctrl-C enabled: returns its result, or raises
// KeyboardInterrupt (or whatever a Python signal handler raised) when interrupted.
template <class Solve>
auto interruptible(Solve&& solve) {
  PythonInterrupt interrupt;
  try {
    py::gil_scoped_release release;  // re-acquired before the handler below runs
    return solve(interrupt.check());
  } catch (const Interrupted&) {
    interrupt.rethrow_if_raised();
    throw;
  }
}

}  // namespace qrl::python
