#pragma once
// Preconditioners for the block CG of block_cg.hpp, acting on several right-hand sides at once.
//   Jacobi       the inverse diagonal.
//   BlockJacobi  the inverse 3×3 diagonal (particle) blocks.
//   TwoLevel     BlockJacobi plus an additive coarse correction P·Ac⁻¹·Pᵀ, where P sums the
//                particles of spatial aggregates (boxes of about two FCC cells) and
//                Ac = Pᵀ·H·P is factorised once by CHOLMOD. The smooth, long-wavelength modes that
//                make a lattice Hessian ill-conditioned are exactly what the coarse space holds;
//                block Jacobi handles the rest.
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "mechanics/block_sparse.hpp"
#include "solvers/cholmod_factor.hpp"

namespace qrl::internal {

class Preconditioner {
 public:
  virtual ~Preconditioner() = default;
  // Z = M⁻¹·R (Z is resized).
  virtual void apply(const MultiVector& R, MultiVector& Z) const = 0;
  virtual std::string name() const = 0;
};

// The inverse diagonal (scalar Jacobi), for comparison.
class Jacobi : public Preconditioner {
 public:
  explicit Jacobi(const BlockSparse3& H);
  void apply(const MultiVector& R, MultiVector& Z) const override;
  std::string name() const override { return "jacobi"; }

 private:
  Eigen::VectorXd inverse_;
};

class BlockJacobi : public Preconditioner {
 public:
  explicit BlockJacobi(const BlockSparse3& H);
  void apply(const MultiVector& R, MultiVector& Z) const override;
  std::string name() const override { return "block-jacobi"; }

 private:
  std::vector<Eigen::Matrix3d> inverse_;
};

class TwoLevel : public Preconditioner {
 public:
  // aggregate[b]: the aggregate of block row b (particle), in [0, aggregates); every aggregate
  // must hold at least one particle. Throws qrl::UnstableLattice if Ac is not positive definite,
  // which proves that H is not (vᵀAc·v = (Pv)ᵀH(Pv)).
  TwoLevel(const BlockSparse3& H, std::vector<int> aggregate, int aggregates);
  void apply(const MultiVector& R, MultiVector& Z) const override;
  std::string name() const override { return "two-level"; }
  long coarse_unknowns() const { return 3L * aggregates_; }

 private:
  BlockJacobi smoother_;
  std::vector<int> aggregate_;
  int aggregates_;
  std::unique_ptr<CholmodFactor> coarse_;
};

// Spatial aggregates of about `per_aggregate` particles: a periodic grid over the box, empty
// boxes dropped. positions: the particles' reference positions (wrapped or not).
std::vector<int> spatial_aggregates(const std::vector<Eigen::Vector3d>& positions,
                                    const Eigen::Vector3d& box, double per_aggregate,
                                    int* aggregates);

}  // namespace qrl::internal
