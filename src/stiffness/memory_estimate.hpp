#pragma once
// The memory model behind qrl/memory.hpp, on counts: what one run of a given size needs, for the
// public estimate_memory and for the tools' up-front refusal (app/resources.hpp).
#include "qrl/lattice_parameters.hpp"
#include "qrl/memory.hpp"
#include "qrl/network.hpp"
#include "qrl/stiffness.hpp"

namespace qrl::internal {

// One run's size: `concurrent` realizations of this size held at once.
struct MemoryCase {
  double particles = 0, bonds = 0, angles = 0;  // of one realization
  StiffnessMethod method = StiffnessMethod::static_response;
  bool fracture = false;                        // quasi_static_fracture (method, solver not read)
  StaticOptions solver;                         // static: which linear solver, as configured
  bool negative_stiffness = false;              // static automatic: CHOLMOD up to a larger size
  int concurrent = 1;                           // realizations held (and solved) at once
  int threads = 1;                              // threads in all: workers and OpenMP
  // Bytes of the fine Hessian's supernodal factor from CHOLMOD's analysis (FactorSize::bytes);
  // negative: not analysed, the fitted law is used.
  double analysed_factor_bytes = -1;
  // --solver petsc (issue 17): the ranks the lattice is split over, those of them on this machine
  // (the estimate is for this machine), and the box side over the cutoff (the halo's share).
  int ranks = 1, ranks_here = 1;
  double side_over_cutoff = 0;
};

// A generated lattice: particles 4N³; bonds and angle springs per particle from the continuum
// density √2/d³ of the FCC (bonds (2√2π/3)·a_cut³ ≈ 20.3 at 1.9, measured 19.9; angle springs
// by integrating over triangles with all sides in (L_min, a_cut), 3.7 at L_min = 1.7, measured
// 3.7; 387 at L_min = 0, measured 342). `threads` as the tools' --threads (0: all cores);
// `realizations` solved in parallel for the static method, one after the other for the others.
MemoryCase lattice_memory_case(const QrlParameters& lattice, StiffnessMethod method, const StaticOptions& solver,
                               int realizations, int threads);
// A network already in memory (e.g. read from a file), solved on `threads` threads (0: all), or
// broken by quasi_static_fracture (`fracture`). When the route factorises the fine Hessian, its
// factor's size is CHOLMOD's analysis of this network.
MemoryCase network_memory_case(const Network& network, StiffnessMethod method, const StaticOptions& solver,
                               int threads, bool fracture = false);

// quasi_static_fracture of a generated lattice, `runs` of them at once over `threads` (0: all).
MemoryCase fracture_memory_case(const QrlParameters& lattice, int runs, int threads);

// CHOLMOD on the fine Hessian, as static_stiffness decides it (before any fallback from CG).
bool factorises_fine_hessian(const MemoryCase& c);

MemoryEstimate estimate_memory(const MemoryCase& c);

}  // namespace qrl::internal
