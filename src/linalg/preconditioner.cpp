#include "linalg/preconditioner.hpp"

#include <Eigen/Cholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <vector>

namespace qrl::internal {

Jacobi::Jacobi(const BlockSparse3& H) : inverse_(H.rows()) {
  for (Eigen::Index b = 0; b < H.rows() / 3; ++b) {
    const Eigen::Vector3d d = H.diagonal_block(static_cast<int>(b)).diagonal();
    for (int k = 0; k < 3; ++k) inverse_(3 * b + k) = d(k) > 0 ? 1.0 / d(k) : 1.0;
  }
}

void Jacobi::apply(const MultiVector& R, MultiVector& Z) const {
  Z = inverse_.asDiagonal() * R;
}

BlockJacobi::BlockJacobi(const BlockSparse3& H) : inverse_(static_cast<size_t>(H.rows() / 3)) {
  for (size_t b = 0; b < inverse_.size(); ++b) {
    const Eigen::Matrix3d d = H.diagonal_block(static_cast<int>(b));
    Eigen::LLT<Eigen::Matrix3d> llt(d);
    Eigen::Matrix3d di = Eigen::Matrix3d::Zero();
    if (llt.info() == Eigen::Success) {
      di = llt.solve(Eigen::Matrix3d::Identity());
    } else {
      // A block that is not positive definite (a particle held only along some directions, or
      // by negative angle springs) falls back to its positive diagonal entries, which keeps the
      // preconditioner symmetric positive definite.
      for (int k = 0; k < 3; ++k) di(k, k) = d(k, k) > 0 ? 1.0 / d(k, k) : 1.0;
    }
    inverse_[b] = di;
  }
}

void BlockJacobi::apply(const MultiVector& R, MultiVector& Z) const {
  Z.resize(R.rows(), R.cols());
  const long blocks = static_cast<long>(inverse_.size());
  // Block by block, so the same bits on any thread count; threaded as the products with H are.
#pragma omp parallel for schedule(static) if (blocks > 8192)
  for (long b = 0; b < blocks; ++b) {
    const auto i = static_cast<Eigen::Index>(3 * b);
    Z.middleRows<3>(i).noalias() = inverse_[size_t(b)] * R.middleRows<3>(i);
  }
}

namespace {

// Moves each group whole into the aggregate of its first row, then renumbers the aggregates that
// are still occupied by first appearance of their old numbers (so without groups nothing moves).
void keep_groups_whole(const std::vector<std::vector<int>>& groups, std::vector<int>& aggregate,
                       int& aggregates) {
  for (const auto& group : groups)
    for (int b : group) aggregate[size_t(b)] = aggregate[size_t(group.front())];
  std::vector<int> renumber(size_t(aggregates), -1);
  for (int a : aggregate) renumber[size_t(a)] = 0;
  int count = 0;
  for (auto& r : renumber)
    if (r == 0) r = count++;
  for (auto& a : aggregate) a = renumber[size_t(a)];
  aggregates = count;
}

// H restricted to the groups' rows, couplings between different groups dropped: block diagonal
// after the rows are numbered group by group (`rows`, the order of the result). Upper triangle.
Eigen::SparseMatrix<double> group_blocks(const BlockSparse3& H, const std::vector<std::vector<int>>& groups,
                                         std::vector<int>& rows) {
  std::vector<int> local(size_t(H.rows() / 3), -1), group_of(size_t(H.rows() / 3), -1);
  rows.clear();
  for (size_t g = 0; g < groups.size(); ++g)
    for (int b : groups[g]) {
      local[size_t(b)] = static_cast<int>(rows.size());
      group_of[size_t(b)] = static_cast<int>(g);
      rows.push_back(b);
    }
  std::vector<Eigen::Triplet<double>> entries;
  for (int b : rows) {
    const int i = local[size_t(b)];
    H.for_each_block(b, [&](int J, const Eigen::Matrix3d& block) {
      const int j = local[size_t(J)];
      if (j < i || group_of[size_t(J)] != group_of[size_t(b)]) return;
      // The upper triangle in local numbering: (3i + r, 3j + c) with 3i + r ≤ 3j + c.
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
          if (3 * i + r <= 3 * j + c) entries.emplace_back(3 * i + r, 3 * j + c, block(r, c));
    });
  }
  const Eigen::Index n = 3 * static_cast<Eigen::Index>(rows.size());
  Eigen::SparseMatrix<double> upper(n, n);
  upper.setFromTriplets(entries.begin(), entries.end());
  return upper;
}

}  // namespace

TwoLevel::TwoLevel(const BlockSparse3& H, std::vector<int> aggregate, int aggregates,
                   const std::vector<std::vector<int>>& strong_groups)
    : smoother_(H), aggregate_(std::move(aggregate)), aggregates_(aggregates) {
  if (!strong_groups.empty()) {
    keep_groups_whole(strong_groups, aggregate_, aggregates_);
    groups_ = std::make_unique<CholmodFactor>(group_blocks(H, strong_groups, grouped_), Ordering::amd);
  }
  // Ac block (A, B) = Σ over particles I ∈ A, J ∈ B of H_IJ, assembled column by column as the
  // upper triangle CHOLMOD takes: column A holds the blocks B ≤ A.
  std::vector<int> start(size_t(aggregates_) + 1, 0);
  for (int a : aggregate_) ++start[size_t(a) + 1];
  for (int a = 0; a < aggregates_; ++a) start[size_t(a) + 1] += start[size_t(a)];
  std::vector<int> members(aggregate_.size());
  {
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (size_t b = 0; b < aggregate_.size(); ++b) members[size_t(fill[size_t(aggregate_[b])]++)] = int(b);
  }
  std::vector<Eigen::Matrix3d> sum(size_t(aggregates_), Eigen::Matrix3d::Zero());
  std::vector<int> touched;
  std::vector<char> seen(size_t(aggregates_), 0);
  std::vector<int> outer(1, 0), inner;
  std::vector<double> value;
  const Eigen::Index n = 3L * aggregates_;
  outer.reserve(size_t(n) + 1);
  for (int A = 0; A < aggregates_; ++A) {
    touched.clear();
    for (int p = start[size_t(A)]; p < start[size_t(A) + 1]; ++p) {
      H.for_each_block(members[size_t(p)], [&](int J, const Eigen::Matrix3d& block) {
        const int B = aggregate_[size_t(J)];
        if (B > A) return;
        if (!seen[size_t(B)]) {
          seen[size_t(B)] = 1;
          touched.push_back(B);
          sum[size_t(B)].setZero();
        }
        sum[size_t(B)] += block;
      });
    }
    std::sort(touched.begin(), touched.end());
    // Column 3A + c at rows 3B + r holds Ac(B, A)(r, c) = Ac(A, B)(c, r) = sum[B](c, r).
    for (int c = 0; c < 3; ++c) {
      for (int B : touched)
        for (int r = 0; r < 3; ++r) {
          if (3 * B + r > 3 * A + c) continue;
          inner.push_back(3 * B + r);
          value.push_back(sum[size_t(B)](c, r));
        }
      outer.push_back(static_cast<int>(inner.size()));
    }
    for (int B : touched) seen[size_t(B)] = 0;
  }
  const Eigen::Map<const Eigen::SparseMatrix<double>> Ac(n, n, static_cast<Eigen::Index>(inner.size()),
                                                         outer.data(), inner.data(), value.data());
  coarse_ = std::make_unique<CholmodFactor>(Eigen::SparseMatrix<double>(Ac), Ordering::metis);
}

void TwoLevel::apply(const MultiVector& R, MultiVector& Z) const {
  smoother_.apply(R, Z);
  const Eigen::Index m = R.cols();
  if (groups_) {
    // The grouped rows: the exact solve of their restricted H replaces block Jacobi's.
    Eigen::MatrixXd gathered(3 * static_cast<Eigen::Index>(grouped_.size()), m);
    for (size_t i = 0; i < grouped_.size(); ++i)
      gathered.middleRows<3>(3 * static_cast<Eigen::Index>(i)) = R.middleRows<3>(3L * grouped_[i]);
    const Eigen::MatrixXd solved = groups_->solve(gathered);
    for (size_t i = 0; i < grouped_.size(); ++i)
      Z.middleRows<3>(3L * grouped_[i]) = solved.middleRows<3>(3 * static_cast<Eigen::Index>(i));
  }
  Eigen::MatrixXd restricted = Eigen::MatrixXd::Zero(3L * aggregates_, m);
  for (size_t b = 0; b < aggregate_.size(); ++b)
    restricted.middleRows<3>(3L * aggregate_[b]) += R.middleRows<3>(static_cast<Eigen::Index>(3 * b));
  const Eigen::MatrixXd correction = coarse_->solve_in_halves(restricted);
  const long blocks = static_cast<long>(aggregate_.size());
#pragma omp parallel for schedule(static) if (blocks > 8192)
  for (long b = 0; b < blocks; ++b)
    Z.middleRows<3>(static_cast<Eigen::Index>(3 * b)) += correction.middleRows<3>(3L * aggregate_[size_t(b)]);
}

std::vector<int> spatial_aggregates(const std::vector<Eigen::Vector3d>& positions,
                                    const Eigen::Vector3d& box, double per_aggregate,
                                    int* aggregates) {
  // Grid cells of equal volume holding per_aggregate particles on average.
  const double cell = std::cbrt(box.prod() * per_aggregate / std::max<size_t>(1, positions.size()));
  int dims[3];
  for (int c = 0; c < 3; ++c) dims[c] = std::max(1, static_cast<int>(std::lround(box[c] / cell)));
  std::vector<int> raw(positions.size());
  for (size_t p = 0; p < positions.size(); ++p) {
    long index = 0;
    for (int c = 0; c < 3; ++c) {
      const double s = positions[p][c] / box[c];
      long k = static_cast<long>(std::floor((s - std::floor(s)) * dims[c]));
      k = std::clamp<long>(k, 0, dims[c] - 1);
      index = index * dims[c] + k;
    }
    raw[p] = static_cast<int>(index);
  }
  // Drop empty grid cells: aggregates numbered by first appearance in grid order.
  std::vector<int> id(static_cast<size_t>(dims[0]) * dims[1] * dims[2], -1);
  for (int r : raw) id[size_t(r)] = 0;
  int count = 0;
  for (auto& v : id)
    if (v == 0) v = count++;
  for (auto& r : raw) r = id[size_t(r)];
  *aggregates = count;
  return raw;
}

}  // namespace qrl::internal
