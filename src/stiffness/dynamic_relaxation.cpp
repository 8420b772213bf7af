// The paper's dynamic relaxation (Tsaplin & Kuzkin 2018, Table 1; conventions §4): strain box and
// particles affinely, integrate with viscous friction until the virial stress is stationary.
#include "stiffness/dynamic_relaxation.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "mechanics/energy.hpp"
#include "common/interrupt.hpp"
#include "common/text.hpp"
#include "qrl/error.hpp"
#include "stiffness/finite_strain.hpp"

namespace qrl::internal {

namespace {



std::string describe(double v, int precision = 3) { return significant(v, precision); }

std::string load_name(int J, double strain) {
  return "e_" + std::to_string(J + 1) + " = " + describe(strain);
}

// Sliding minimum and maximum of each stress component over the last `blocks` blocks of
// `block` steps: the window is blocks·block ≥ window steps and moves on block by block.
class SlidingRange {
 public:
  SlidingRange(long window, long block)
      : block_(block), blocks_((window + block - 1) / block), lo_(blocks_), hi_(blocks_) {
    reset_block();
  }

  // Adds one step; true when a block was completed by it.
  bool add(const Vector6d& s) {
    block_lo_ = block_lo_.cwiseMin(s);
    block_hi_ = block_hi_.cwiseMax(s);
    if (++in_block_ < block_) return false;
    lo_[static_cast<size_t>(next_)] = block_lo_;
    hi_[static_cast<size_t>(next_)] = block_hi_;
    next_ = (next_ + 1) % blocks_;
    filled_ = std::min(filled_ + 1, blocks_);
    reset_block();
    return true;
  }

  bool full() const { return filled_ == blocks_; }

  // max − min of each component over the window (valid when full()).
  Vector6d range() const {
    Vector6d lo = lo_[0], hi = hi_[0];
    for (long b = 1; b < blocks_; ++b) {
      lo = lo.cwiseMin(lo_[static_cast<size_t>(b)]);
      hi = hi.cwiseMax(hi_[static_cast<size_t>(b)]);
    }
    return hi - lo;
  }

 private:
  void reset_block() {
    in_block_ = 0;
    block_lo_.setConstant(std::numeric_limits<double>::infinity());
    block_hi_.setConstant(-std::numeric_limits<double>::infinity());
  }
  long block_, blocks_, in_block_ = 0, next_ = 0, filled_ = 0;
  std::vector<Vector6d> lo_, hi_;
  Vector6d block_lo_, block_hi_;
};

double median_bond_stiffness(const SpringSystem& system) {
  std::vector<double> k;
  k.reserve(system.bonds.size());
  for (const auto& b : system.bonds) k.push_back(b.stiffness);
  const size_t mid = k.size() / 2;
  std::nth_element(k.begin(), k.begin() + static_cast<long>(mid), k.end());
  double median = k[mid];
  if (k.size() % 2 == 0) median = 0.5 * (median + *std::max_element(k.begin(), k.begin() + static_cast<long>(mid)));
  return median;
}

}  // namespace

DynamicScales resolve_scales(const SpringSystem& system, const DynamicOptions& o) {
  DynamicScales s;
  s.bond_stiffness = o.bond_stiffness > 0 ? o.bond_stiffness : median_bond_stiffness(system);
  if (!(s.bond_stiffness > 0 && std::isfinite(s.bond_stiffness)))
    throw InvalidInput("dynamic_stiffness: the median bond stiffness is " +
                       describe(s.bond_stiffness) +
                       ", not positive: give the characteristic bond stiffness c_L explicitly");
  if (o.dmin_over_d > 0) {
    s.dmin_over_d = o.dmin_over_d;
  } else {
    double k_max = 0;
    for (const auto& b : system.bonds) k_max = std::max(k_max, b.stiffness);
    if (!(k_max > 0))
      throw InvalidInput("dynamic_stiffness: no bond has a positive stiffness: give d_min/d or "
                         "the time step explicitly");
    s.dmin_over_d = s.bond_stiffness / k_max;
  }
  const double pi = std::acos(-1.0);
  s.time_step = o.time_step > 0 ? o.time_step
                                : o.time_step_factor * pi * std::sqrt(s.dmin_over_d) *
                                      std::sqrt(o.mass / s.bond_stiffness);
  s.friction = o.friction > 0 ? o.friction : o.friction_factor * std::sqrt(s.bond_stiffness * o.mass);
  if (!(s.time_step > 0 && std::isfinite(s.time_step) && s.friction > 0 && std::isfinite(s.friction)))
    throw InvalidInput("dynamic_stiffness: time step " + describe(s.time_step) + " and friction " +
                       describe(s.friction) + " must be positive and finite");
  return s;
}

namespace {

// The checkpoint of step `step` (time step dt), to the options' callback and to *history.
void record_checkpoint(int J, double strain, long step, double dt, Clock::time_point start, const Vector6d& sigma,
                       const Vector6d& response, double relative_change, const DynamicOptions& o,
                       std::vector<DynamicCheckpoint>* history) {
  DynamicCheckpoint c;
  c.voigt = J;
  c.strain = strain;
  c.step = step;
  c.time = static_cast<double>(step) * dt;
  c.wall_seconds = seconds_since(start);
  c.stress = sigma;
  c.column = response / strain;
  c.relative_change = relative_change;
  if (o.checkpoint) o.checkpoint(c);
  if (history != nullptr) history->push_back(c);
}

}  // namespace

DynamicRun relax_at_strain(const SpringSystem& system, int J, double strain,
                           const Vector6d& sigma0, const DynamicScales& scales,
                           const DynamicOptions& o, Clock::time_point start,
                           std::vector<DynamicCheckpoint>* history) {
  const auto run_start = Clock::now();
  const Eigen::Matrix3d F = voigt_deformation(J, strain);
  const Eigen::Matrix3d B = F * system.box.asDiagonal();
  const double volume = B.determinant();
  const std::vector<int> relevant = relevant_components(o.load_cases, J);

  // All buffers allocated once; the loop allocates nothing.
  Eigen::VectorXd x = affine_positions(system, F);
  Eigen::VectorXd v = Eigen::VectorXd::Zero(x.size());
  Eigen::VectorXd g = Eigen::VectorXd::Zero(x.size());
  const double dt = scales.time_step;
  const double h = 0.5 * scales.friction * dt / o.mass;
  const double keep = (1 - h) / (1 + h), kick = (dt / o.mass) / (1 + h);

  SlidingRange range(o.window, std::max(1L, o.window / 10));
  double relative_change = std::numeric_limits<double>::quiet_NaN();
  const long progress_every = 10000;

  DynamicRun run;
  run.voigt = J;
  run.strain = strain;
  for (long step = 0;; ++step) {
    internal::throw_if_interrupted(o.interrupt, "dynamic relaxation");
    const EnergyTerms terms = evaluate_energy(system, B, x, &g);
    const Vector6d sigma = stress_to_voigt(terms.virial) / volume;
    const Vector6d response = sigma - sigma0;
    if (!response.allFinite())
      throw SolverFailure("dynamic relaxation, " + load_name(J, strain) + ": the stress became " +
                          "non-finite at step " + std::to_string(step) + " (time step " +
                          describe(dt) + " too large for the stiffest springs?)");
    bool converged = false;
    if (range.add(sigma) && range.full()) {
      const Vector6d spread = range.range();
      double scale = 0, change = 0;
      for (int I : relevant) {
        scale = std::max(scale, std::abs(response(I)));
        change = std::max(change, spread(I));
      }
      relative_change = change / std::max(scale, std::numeric_limits<double>::min());
      converged = relative_change < o.tolerance;
    }
    const bool last = converged || step >= o.max_steps;
    if (step % o.checkpoint_interval == 0 || last)
      record_checkpoint(J, strain, step, dt, start, sigma, response, relative_change, o, history);
    if (o.progress && ((step > 0 && step % progress_every == 0) || last))
      o.progress("dynamic " + load_name(J, strain) + ": step " + std::to_string(step) +
                 ", relative change " + describe(relative_change) + ", C_" +
                 std::to_string(relevant.front() + 1) + std::to_string(J + 1) + " ~ " +
                 describe(response(relevant.front()) / strain, 10) + ", " +
                 describe(seconds_since(run_start)) + " s" + (converged ? " (converged)" : ""));
    if (converged) {
      run.steps = step;
      run.time = static_cast<double>(step) * dt;
      run.relative_change = relative_change;
      run.stress = sigma;
      run.wall_seconds = seconds_since(run_start);
      return run;
    }
    if (step >= o.max_steps)
      throw SolverFailure("dynamic relaxation, " + load_name(J, strain) + ": the stress did not " +
                          "converge in " + std::to_string(o.max_steps) +
                          " steps (relative change over the last " + std::to_string(o.window) +
                          " steps " + describe(relative_change) + ", tolerance " +
                          describe(o.tolerance) + "); raise the step limit or the tolerance");
    // Leapfrog, friction at the midpoint (see dynamic_relaxation.hpp).
    v = keep * v - kick * g;
    x += dt * v;
  }
}

}  // namespace qrl::internal

namespace qrl {

DynamicResult dynamic_stiffness(const Network& network, const DynamicOptions& options) {
  using namespace internal;
  const auto start = Clock::now();
  std::string invalid;
  if (!options.is_valid(&invalid)) throw InvalidInput("dynamic_stiffness: " + invalid);
  const SpringSystem system = prepare_cross_check(network, "dynamic_stiffness");
  const DynamicScales scales = resolve_scales(system, options);

  DynamicResult result;
  result.time_step = scales.time_step;
  result.friction = scales.friction;
  result.bond_stiffness = scales.bond_stiffness;
  result.dmin_over_d = scales.dmin_over_d;
  result.measured = load_case_columns(options.load_cases);
  result.columns.setConstant(std::numeric_limits<double>::quiet_NaN());
  // σ(0): zero at the stress-free reference up to round-off; subtracted all the same.
  result.reference_stress =
      stress_to_voigt(evaluate_energy(system, system.box.asDiagonal(), system.positions, nullptr)
                           .virial) /
      network.volume();
  auto* history = options.record_history ? &result.history : nullptr;
  const double eps = options.strain;
  for (int J : result.measured) {
    const DynamicRun plus =
        relax_at_strain(system, J, eps, result.reference_stress, scales, options, start, history);
    result.runs.push_back(plus);
    result.total_steps += plus.steps;
    if (options.central_differences) {
      const DynamicRun minus = relax_at_strain(system, J, -eps, result.reference_stress, scales,
                                               options, start, history);
      result.runs.push_back(minus);
      result.total_steps += minus.steps;
      result.columns.col(J) = (plus.stress - minus.stress) / (2 * eps);
    } else {
      result.columns.col(J) = (plus.stress - result.reference_stress) / eps;
    }
  }
  result.C = assemble_stiffness(options.load_cases, result.columns, &result.asymmetry);
  result.wall_seconds = seconds_since(start);
  return result;
}

// What is out of range in o, and the allowed range; empty when nothing is.
static std::string problem_of(const DynamicOptions& o) {
  if (const std::string s = internal::strain_out_of_range(o.strain); !s.empty()) return s;
  if (!(o.tolerance > 0 && o.tolerance < 1)) return "tolerance must lie in (0, 1)";
  if (o.window < 1 || o.max_steps < o.window || o.checkpoint_interval < 1)
    return "need window >= 1, max_steps >= window and checkpoint_interval >= 1";
  if (!(o.mass > 0 && std::isfinite(o.mass))) return "the mass must be positive and finite";
  if (!(o.friction_factor > 0 && o.time_step_factor > 0 && o.bond_stiffness >= 0 &&
        o.dmin_over_d >= 0 && o.time_step >= 0 && o.friction >= 0))
    return "friction_factor and time_step_factor must be positive; "
           "bond_stiffness, dmin_over_d, time_step and friction >= 0 (0: default)";
  return "";
}

bool DynamicOptions::is_valid(std::string* why) const {
  return internal::valid_unless(problem_of(*this), why);
}

}  // namespace qrl
