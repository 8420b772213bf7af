#pragma once
// Preconditioners for the block CG of block_cg.hpp, acting on several right-hand sides at once.
//   Jacobi       the inverse diagonal.
//   BlockJacobi  the inverse 3×3 diagonal (particle) blocks.
//   TwoLevel     BlockJacobi plus an additive coarse correction P·Ac⁻¹·Pᵀ, where P sums the
//                particles of spatial aggregates (boxes of about two FCC cells) and
//                Ac = Pᵀ·H·P is factorised once by CHOLMOD. The smooth, long-wavelength modes that
//                make a lattice Hessian ill-conditioned are exactly what the coarse space holds;
//                block Jacobi handles the rest.
//                Under stiffness contrast, groups of particles joined by strong springs are
//                solved exactly together in the smoother (one CHOLMOD factor of H restricted to
//                each group) and kept whole inside one aggregate: the coarse space then never
//                stretches a strong spring, and the smoother sees each group as one rigid or
//                floppy body held by the soft springs around it, so the condition number of M⁻¹H
//                no longer grows with the contrast (measured in static_stiffness.cpp).
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "linalg/block_sparse.hpp"
#include "linalg/cholmod_factor.hpp"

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
  // strong_groups: block rows to be solved together (each of two or more distinct rows, no row
  // in two groups); each group is moved whole into the aggregate of its first row. H restricted
  // to a group is a principal submatrix of H, so a group that is not positive definite proves
  // the same of H (qrl::UnstableLattice).
  TwoLevel(const BlockSparse3& H, std::vector<int> aggregate, int aggregates,
           const std::vector<std::vector<int>>& strong_groups = {});
  void apply(const MultiVector& R, MultiVector& Z) const override;
  std::string name() const override { return "two-level"; }
  long coarse_unknowns() const { return 3L * aggregates_; }
  // Block rows solved in groups by the smoother (0 without strong springs).
  long grouped_rows() const { return static_cast<long>(grouped_.size()); }

 private:
  BlockJacobi smoother_;
  std::vector<int> grouped_;                  // the block rows of all strong groups, in factor order
  std::unique_ptr<CholmodFactor> groups_;     // H restricted to the groups (block diagonal)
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
