#pragma once
// The fill-reducing ordering of a sparse Cholesky factorisation (CHOLMOD), a choice of the linear
// algebra that StaticOptions::ordering passes down. Its names ("metis", "amd") are with the other
// option names in qrl/stiffness.hpp (to_string, from_string).
namespace qrl {

enum class Ordering {
  metis,  // nested dissection (METIS): the least fill on 3-D lattices, the default
  amd,    // approximate minimum degree: cheaper to compute, more fill at large N
};

}  // namespace qrl
