// Sequentially linear fracture (qrl/fracture.hpp).
//
// The state of a damaged network is its relaxed response to unit strains, U = H⁻¹Ξ (one column
// per Voigt strain), over the active degrees of freedom (particles not pruned, one particle fixed
// against the translations). Every spring s then has the relaxed elongation per unit strain
//   w_s = ∂q/∂ε − Σ_p (∂q/∂x_p)ᵀ·U_p,
// from which follow, each a sum over the springs in one pass:
//   V·C = Σ k_s·w_s·w_sᵀ                (the energy form: variational, no cancellation),
//   F   = Σ k_s·(∂q/∂x)_s·w_sᵀ          (the residual force of U: zero for the exact U, measured
//                                        against (Σ k_s²·|∂q/∂x|²·|∂q/∂ε|²)^½, Ξ's size),
// and the strain of bond b under the load factor λ: λ·(w_bᵀê)/r0_b, ê the unit load's strain.
//
// Removing spring s (stiffness k, gradients g = ∂q/∂u, h = ∂q/∂ε) changes H, Ξ and B by rank-one
// terms; with z = H⁻¹g and d = 1 − k·gᵀz (= det H'/det H):
//   U' = U − (k/d)·z·w_sᵀ,     V·C' = V·C − (k/d)·w_s·w_sᵀ        (Sherman–Morrison),
// and the factor of H' = H − k·g·gᵀ is CHOLMOD's rank-one downdate of that of H. Only U is
// updated so; C is then recomputed in the energy form above (the same pass gives every w and the
// residual, and the energy form does not accumulate the updates' round-off). d → 0 means
// H' is singular: the removal leaves a mechanism whose null vector is z (H'z = d·g = 0), so the
// mechanism's particles are the support of z; d < 0 means H' is indefinite (possible only with
// negative springs).
//
// The certificate of an event. The computed U carries an error ΔU = U* − U = H⁻¹R, R = Ξ − H·U the
// true residual force (measured from the springs, not carried by the updates). The bond strain per
// unit load is t_b = w_bᵀê/r0_b, ê the unit load's strain; to first order in R
//   t_b* − t_b = (−g_bᵀδ + w_bᵀΔê)/r0_b,   δ = H⁻¹(R·ê) = ΔU·ê,
// and under uniaxial stress ê = C⁻¹σ̂ moves with C: the energy form makes the computed V·C exceed
// the exact one by ΔUᵀHΔU (positive semidefinite), so (V·δC)·ê = ΔUᵀR·ê = Rᵀδ and Δê = C⁻¹Rᵀδ/V
// (zero under uniaxial strain, where ê is fixed). δ is solved with the current factor, which is
// exact to its round-off when fresh and within its accumulated modifications' round-off otherwise;
// the estimate doubles the first-order terms, covering that solve's relative error up to 1/2 and the
// second-order terms, and adds the round-off of evaluating w_bᵀê (8u·(|h_b|ᵀ|ê| + Σ|g|ᵀ|U||ê|)).
// The load factor λ_b = ε_c/t_b thus lies in [ε_c/(t_b + e_b), ε_c/(t_b − e_b)], and the choice
// of the next bond (the lowest index among the loads within kTie of the lowest) is certain when
// every bond's interval lies wholly inside or wholly outside the tie threshold's. When it is not,
// or the chosen load's relative error exceeds load_tolerance, the update route refactorises (the
// state is then the bits the refactorize route computes) and a fresh state is refined by steps
// U += H⁻¹R; if even that cannot decide, the run refuses (SolverFailure, exit 4), naming the event.
// The mechanism test |d| ≤ kMechanism and d < 0 are decided on a fresh factor likewise: a d below
// kDoubt read from a modified factor is recomputed after refactorising.
#include "qrl/fracture.hpp"

#include <Eigen/Cholesky>
#include <Eigen/SparseCore>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "common/enum_names.hpp"
#include "common/interrupt.hpp"
#include "common/text.hpp"
#include "linalg/cholmod_factor.hpp"
#include "mechanics/linear_response.hpp"
#include "mechanics/spring_system.hpp"
#include "qrl/error.hpp"
#include "qrl/stiffness.hpp"

namespace qrl {

namespace {

using internal::Clock;
using internal::seconds_since;
using Vector6 = Eigen::Matrix<double, 6, 1>;
using Response = Eigen::Matrix<double, Eigen::Dynamic, 6>;

// |d| below this: the removal leaves a mechanism. d is a ratio of determinants, 1 for a spring
// that H does not need and 0 for one it cannot do without; its round-off is ~1e-16·κ(H), far
// below 1e-8 for the lattices qrl solves (κ ≲ 1e6), and a spring that a mechanism is that close
// to needing holds nothing worth keeping.
constexpr double kMechanism = 1e-8;

// m/|m| for any finite nonzero m, without overflow or underflow: m is first scaled by the power of
// two that brings its largest component into [1/2, 1) (exact), so its squared norm lies in [1/4, 3).
// Powers of two commute with rounding: wherever |m|² itself is a normal double this gives the bits
// of m.normalized(), and for (1e-160, 0, 0) or (1e154, 1e154, 0) what it gives at (1, 0, 0), (1, 1, 0).
Eigen::Vector3d unit_direction(const Eigen::Vector3d& m) {
  int exponent = 0;
  std::frexp(m.cwiseAbs().maxCoeff(), &exponent);
  const Eigen::Vector3d scaled(std::ldexp(m.x(), -exponent), std::ldexp(m.y(), -exponent),
                               std::ldexp(m.z(), -exponent));
  return scaled.normalized();
}
// A particle belongs to a mechanism when it moves by more than this fraction of the largest
// motion of the null vector (round-off elsewhere is ~1e-16 of it).
constexpr double kSupport = 1e-6;
// Load factors this close (relative) are a tie, broken by the lowest bond index: symmetric
// lattices (perfect FCC) have many bonds at the same load, equal only to round-off, and so do
// bonds in series in a damaged network when k·r0 is the same (c_L). The band is 100× the loads'
// certified accuracy (load_tolerance's default): tied loads computed within their error bounds
// fall inside it, and a bond whose interval straddles its edge is rare (the certificate refreshes
// then).
constexpr double kTie = 1e-6;
// d below this, read from a factor modified since it was computed, is recomputed on a fresh one:
// the modifications' accumulated round-off moves d by far less (≲ updates·u·κ(H)) for any lattice
// whose factor still gives a residual within residual_tolerance.
constexpr double kDoubt = 1e-3;
// Refinement steps U += H⁻¹R a fresh state may take before an undecided event is refused.
constexpr int kRefinements = 2;
// The unit round-off, and the factor on it for evaluating an elongation w_bᵀê: a sum of the bond's
// strain term and two particles' 3×6 products, each rounded (a bound γ_n = n·u/(1 − n·u) with n ≤ 8).
constexpr double kRoundOff = 8 * std::numeric_limits<double>::epsilon() / 2;

const std::pair<FractureLoad, const char*> kLoads[] = {{FractureLoad::stress, "stress"},
                                                         {FractureLoad::strain, "strain"}};
const std::pair<FractureRoute, const char*> kRoutes[] = {{FractureRoute::automatic, "auto"},
                                                           {FractureRoute::update, "update"},
                                                           {FractureRoute::refactorize, "refactorize"}};
const std::pair<FractureStopRule, const char*> kStopRules[] = {{FractureStopRule::failure, "failure"},
                                                                 {FractureStopRule::peak, "peak"}};
const std::pair<FractureStop, const char*> kStops[] = {{FractureStop::modulus, "modulus"},
                                                         {FractureStop::no_bond_in_tension, "no bond in tension"},
                                                         {FractureStop::lost_definiteness, "lost definiteness"},
                                                         {FractureStop::max_breaks, "max breaks"},
                                                         {FractureStop::past_peak, "past peak"}};

// The peak rule (FractureStopRule::peak, qrl/fracture.hpp): before the next break, with the
// modulus along m now `modulus` (user units, as FractureEvent::modulus), whether (a) it is below
// peak_modulus_fraction of the peak event's and (b) the last peak_window events' stresses are
// all below peak_stress_fraction of the peak.
bool past_peak(const FractureResult& result, double modulus, const FractureOptions& options) {
  const auto& events = result.events;
  if (result.peak_event < 0 || static_cast<long>(events.size()) < options.peak_window) return false;
  if (!(modulus < options.peak_modulus_fraction * events[static_cast<size_t>(result.peak_event)].modulus))
    return false;
  const double ceiling = options.peak_stress_fraction * result.strength;
  for (size_t k = events.size() - static_cast<size_t>(options.peak_window); k < events.size(); ++k)
    if (!(events[k].stress_m < ceiling)) return false;
  return true;
}

// σ̂ = m⊗m as a Voigt stress, ĝ = m⊗m as a Voigt strain (engineering shear: doubled off-diagonal).
Vector6 stress_of(const Eigen::Vector3d& m) {
  Vector6 v;
  v << m.x() * m.x(), m.y() * m.y(), m.z() * m.z(), m.y() * m.z(), m.x() * m.z(), m.x() * m.y();
  return v;
}
Vector6 strain_of(const Eigen::Vector3d& m) {
  Vector6 v = stress_of(m);
  v.tail<3>() *= 2.0;
  return v;
}

class Fracture {
 public:
  Fracture(const Network& network, const FractureOptions& options)
      : options_(options), system_(internal::make_spring_system(network)) {
    internal::require_stress_free(system_);
    unit_ = internal::natural_units(system_);
    to_user_ = unit_.stiffness / unit_.length;
    internal::rescale(system_, unit_);
    springs_ = internal::spring_gradients(system_);
    bonds_ = static_cast<long>(system_.bonds.size());
    alive_.assign(springs_.size(), 1);
    pruned_.assign(static_cast<size_t>(system_.particles), 0);
    volume_ = system_.box.prod();
    // Angle springs by arm bond: removed with it.
    std::map<std::pair<int, int>, long> bond_of;
    for (long b = 0; b < bonds_; ++b) {
      const auto& bond = system_.bonds[static_cast<size_t>(b)];
      bond_of[{std::min(bond.i, bond.j), std::max(bond.i, bond.j)}] = b;
    }
    angles_of_bond_.resize(static_cast<size_t>(bonds_));
    for (size_t a = 0; a < system_.angles.size(); ++a) {
      const auto& s = system_.angles[a];
      for (int arm : {s.arm1, s.arm2}) {
        const auto it = bond_of.find({std::min(s.vertex, arm), std::max(s.vertex, arm)});
        if (it != bond_of.end())
          angles_of_bond_[static_cast<size_t>(it->second)].push_back(static_cast<long>(bonds_ + a));
      }
    }
    spring_count_.assign(static_cast<size_t>(system_.particles), 0);
    for (const auto& s : springs_)
      for (int p = 0; p < s.count; ++p) ++spring_count_[static_cast<size_t>(s.particle[p])];
  }

  FractureResult run();

 private:
  struct Choice;
  void start(FractureResult& result, Vector6* unit_strain);
  void keep_residual(long event);
  bool stops(long event, double now, FractureResult& result) const;
  FractureEvent event_of(long event, const Choice& choice, double now) const;
  bool break_bond(long b, bool update);

  // Degrees of freedom: 3 per active particle, the fixed one and pruned ones excluded.
  void number_dofs() {
    fixed_ = -1;
    int best = -1;
    for (int p = 0; p < system_.particles; ++p)
      if (!pruned_[static_cast<size_t>(p)] && spring_count_[static_cast<size_t>(p)] > best)
        best = spring_count_[static_cast<size_t>(p)], fixed_ = p;
    dof_.assign(static_cast<size_t>(system_.particles), -1);
    int next = 0;
    for (int p = 0; p < system_.particles; ++p)
      if (p != fixed_ && !pruned_[static_cast<size_t>(p)]) dof_[static_cast<size_t>(p)] = next, next += 3;
    dofs_ = next;
  }

  // H (upper triangle) and Ξ of the intact springs, then U = H⁻¹Ξ with one step of refinement.
  void factorize() {
    number_dofs();
    std::vector<Eigen::Triplet<double>> entries;
    Response xi = Response::Zero(dofs_, 6);
    for (size_t s = 0; s < springs_.size(); ++s) {
      if (!alive_[s]) continue;
      const auto& sp = springs_[s];
      for (int a = 0; a < sp.count; ++a) {
        const int ra = dof_[static_cast<size_t>(sp.particle[a])];
        if (ra < 0) continue;
        xi.middleRows<3>(ra) += sp.stiffness * sp.gradient[a] * sp.strain.transpose();
        for (int b = 0; b < sp.count; ++b) {
          const int rb = dof_[static_cast<size_t>(sp.particle[b])];
          if (rb < ra) continue;
          const Eigen::Matrix3d K = sp.stiffness * sp.gradient[a] * sp.gradient[b].transpose();
          for (int x = 0; x < 3; ++x)
            for (int y = 0; y < 3; ++y)
              if (rb > ra || y >= x) entries.emplace_back(ra + x, rb + y, K(x, y));
        }
      }
    }
    Eigen::SparseMatrix<double> upper(dofs_, dofs_);
    upper.setFromTriplets(entries.begin(), entries.end());
    upper.makeCompressed();
    factor_ = std::make_unique<internal::CholmodFactor>(upper, Ordering::metis);
    if (factor_nonzeros_ == 0) factor_nonzeros_ = static_cast<long>(factor_->statistics().factor_nonzeros);
    ++refactorizations_;
    // The force scale: ‖Ξ‖ as if no spring's k·g·hᵀ cancelled another's (Ξ itself vanishes for
    // inversion-symmetric lattices, and nearly so for others).
    double scale = 0;
    for (size_t s = 0; s < springs_.size(); ++s) {
      if (!alive_[s]) continue;
      const auto& sp = springs_[s];
      double g2 = 0;
      for (int p = 0; p < sp.count; ++p) g2 += sp.gradient[p].squaredNorm();
      scale += sp.stiffness * sp.stiffness * g2 * sp.strain.squaredNorm();
    }
    force_scale_ = std::sqrt(scale);
    U_ = factor_->solve(xi);
    const Eigen::SparseMatrix<double> H = upper.selfadjointView<Eigen::Upper>();
    const Response r = xi - H * U_;
    U_ += factor_->solve(r);
    fresh_ = true;
  }

  // A fresh factorisation of the current state, asked for by the certificate.
  void refresh() {
    factorize();
    measure();
    ++refreshes_;
  }

  // One step U += H⁻¹R of iterative refinement with the current (fresh) factor.
  void refine() {
    U_ += factor_->solve(residual_force_);
    measure();
    ++refinements_;
  }

  // The relaxed elongation per unit strain w_s of one spring under the current U.
  Vector6 elongation(const internal::SpringGradient& sp) const {
    Vector6 w = sp.strain;
    for (int p = 0; p < sp.count; ++p) {
      const int r = dof_[static_cast<size_t>(sp.particle[p])];
      if (r >= 0) w.noalias() -= U_.middleRows<3>(r).transpose() * sp.gradient[p];
    }
    return w;
  }

  // w_s of every intact spring, V·C, and the residual force relative to ‖Ξ‖.
  void measure() {
    w_.resize(static_cast<Eigen::Index>(springs_.size()), 6);
    Matrix6d vc = Matrix6d::Zero();
    Response force = Response::Zero(dofs_, 6);
    for (size_t s = 0; s < springs_.size(); ++s) {
      if (!alive_[s]) continue;
      const auto& sp = springs_[s];
      const Vector6 w = elongation(sp);
      w_.row(static_cast<Eigen::Index>(s)) = w.transpose();
      vc.noalias() += sp.stiffness * w * w.transpose();
      for (int p = 0; p < sp.count; ++p) {
        const int r = dof_[static_cast<size_t>(sp.particle[p])];
        if (r >= 0) force.middleRows<3>(r).noalias() += sp.stiffness * sp.gradient[p] * w.transpose();
      }
    }
    C_ = 0.5 * (vc + vc.transpose()) / volume_;
    residual_ = force_scale_ > 0 ? force.norm() / force_scale_ : 0.0;
    residual_force_ = std::move(force);
  }

  double modulus(const Matrix6d& C, Vector6* unit_strain) const {
    if (options_.load == FractureLoad::strain) {
      *unit_strain = strain_of(m_);
      return strain_of(m_).dot(C * strain_of(m_));
    }
    const Eigen::LDLT<Matrix6d> ldlt(C);
    *unit_strain = ldlt.solve(stress_of(m_));
    const double compliance = stress_of(m_).dot(*unit_strain);
    return compliance > 0 ? 1.0 / compliance : 0.0;
  }

  // Dense ∂q/∂u of spring s over the active dofs (zero elsewhere) and its nonzeros.
  std::vector<std::pair<int, double>> gradient_entries(size_t s) const {
    std::vector<std::pair<int, double>> out;
    const auto& sp = springs_[s];
    for (int p = 0; p < sp.count; ++p) {
      const int r = dof_[static_cast<size_t>(sp.particle[p])];
      if (r < 0) continue;
      for (int x = 0; x < 3; ++x) out.emplace_back(r + x, sp.gradient[p](x));
    }
    return out;
  }

  void kill(size_t s) {
    if (!alive_[s]) return;
    alive_[s] = 0;
    ++removed_in_event_;
    const auto& sp = springs_[s];
    for (int p = 0; p < sp.count; ++p) --spring_count_[static_cast<size_t>(sp.particle[p])];
  }

  // Prunes the particles of the mechanism z with all their springs. z moves the mechanism
  // relative to the fixed particle; when the fixed particle is in the mechanism itself, z moves
  // everything else instead, so the mechanism is the smaller of z's support and the rest.
  void prune_mechanism(const Eigen::VectorXd& z) {
    double largest = 0;
    for (int p = 0; p < system_.particles; ++p) {
      const int r = dof_[static_cast<size_t>(p)];
      if (r >= 0) largest = std::max(largest, z.segment<3>(r).norm());
    }
    std::vector<int> moving, still;
    for (int p = 0; p < system_.particles; ++p) {
      if (pruned_[static_cast<size_t>(p)]) continue;
      const int r = dof_[static_cast<size_t>(p)];
      (r >= 0 && z.segment<3>(r).norm() > kSupport * largest ? moving : still).push_back(p);
    }
    for (const int p : moving.size() <= still.size() ? moving : still) {
      pruned_[static_cast<size_t>(p)] = 1;
      ++rattlers_;
    }
    for (size_t s = 0; s < springs_.size(); ++s) {
      if (!alive_[s]) continue;
      const auto& sp = springs_[s];
      for (int p = 0; p < sp.count; ++p)
        if (pruned_[static_cast<size_t>(sp.particle[p])]) {
          kill(s);
          break;
        }
    }
    // Particles left without springs carry nothing either.
    for (int p = 0; p < system_.particles; ++p)
      if (!pruned_[static_cast<size_t>(p)] && spring_count_[static_cast<size_t>(p)] == 0)
        pruned_[static_cast<size_t>(p)] = 1, ++rattlers_;
  }

  Eigen::VectorXd dense_gradient(size_t s) const {
    Eigen::VectorXd gd = Eigen::VectorXd::Zero(dofs_);
    for (const auto& [r, v] : gradient_entries(s)) gd(r) = v;
    return gd;
  }

  // Removes spring s; `solved`, when given, is H⁻¹g of s under the current factor. Returns false
  // when the removal would leave H indefinite.
  bool remove(size_t s, bool update, const Eigen::VectorXd* solved = nullptr) {
    const auto& sp = springs_[s];
    Eigen::VectorXd gd = dense_gradient(s);
    Eigen::VectorXd z = solved ? *solved : Eigen::VectorXd(factor_->solve(gd));
    double d = 1.0 - sp.stiffness * gd.dot(z);
    if (update && !fresh_ && (d < kDoubt)) {  // decided on a fresh factor (the certificate)
      factorize();
      ++refreshes_;
      gd = dense_gradient(s);
      z = Eigen::VectorXd(factor_->solve(gd));
      d = 1.0 - sp.stiffness * gd.dot(z);
    }
    if (std::abs(d) <= kMechanism) {
      kill(s);
      prune_mechanism(z);
      factorize();
      return true;
    }
    if (d < 0) return false;
    kill(s);
    if (!update) {
      factorize();
      return true;
    }
    const Vector6 w = elongation(sp);  // under the U of the removals before this one
    U_.noalias() -= (sp.stiffness / d) * z * w.transpose();
    std::vector<std::pair<int, double>> c;
    const double root = std::sqrt(std::abs(sp.stiffness));
    for (const auto& [r, v] : gradient_entries(s)) c.emplace_back(r, root * v);
    try {
      factor_->modify(c, sp.stiffness < 0);  // removing k < 0 raises H: an update
    } catch (const UnstableLattice&) {
      // A pivot ≤ 0 in the downdated factor where d (decided on a fresh factor when small) says
      // H' is definite: the downdate's round-off. Start afresh; a fresh factorisation that fails
      // too is a true instability, reported as such.
      factorize();
      ++refreshes_;
      return true;
    }
    fresh_ = false;
    return true;
  }

  // The next bond to break under the unit strain ê of the load, with its certificate (the header
  // of this file): every intact bond's strain per unit load t_b and its error estimate, the tie
  // set, and whether every bond's membership of it is certain. `first_removal` (when ≥ 0) is the
  // spring whose H⁻¹g the caller wants: solved with δ in one pass over the factor, into *z.
  struct Choice {
    long bond = -1;  // -1: no bond in tension
    double load = 0, load_error = 0, gap = std::numeric_limits<double>::infinity();
    bool decided = false;
    std::string doubt;  // when not decided: the bond whose interval crosses the threshold
  };
  Choice choose(const Vector6& e) {
    Choice out;
    // In strain per unit load t = 1/λ (no division per bond): the lowest load is the largest t.
    std::vector<double>& t = strain_per_load_;
    t.assign(static_cast<size_t>(bonds_), 0.0);
    double largest = 0;
    for (long b = 0; b < bonds_; ++b) {
      if (!alive_[static_cast<size_t>(b)]) continue;
      t[static_cast<size_t>(b)] = w_.row(b).dot(e.transpose()) / system_.bonds[static_cast<size_t>(b)].rest_length;
      largest = std::max(largest, t[static_cast<size_t>(b)]);
    }
    if (!(largest > 0)) return out;
    for (long b = 0; b < bonds_ && out.bond < 0; ++b)
      if (alive_[static_cast<size_t>(b)] && t[static_cast<size_t>(b)] * (1 + kTie) >= largest) out.bond = b;
    out.load = options_.break_strain / t[static_cast<size_t>(out.bond)];
    // δ = H⁻¹(R·ê), with the first removal's H⁻¹g in the same pass, and Δê = C⁻¹Rᵀδ/V (stress).
    Eigen::MatrixXd rhs(dofs_, 2);
    rhs.col(0) = residual_force_ * e;
    const long first = first_removal(out.bond);
    rhs.col(1) = dense_gradient(static_cast<size_t>(first));
    const Eigen::MatrixXd solved = factor_->solve(rhs);
    first_removal_ = first;
    first_solved_ = solved.col(1);
    const Eigen::VectorXd delta = solved.col(0);
    Vector6 de = Vector6::Zero();
    if (options_.load == FractureLoad::stress)
      de = Eigen::LDLT<Matrix6d>(C_ * volume_).solve(residual_force_.transpose() * delta);
    const Eigen::VectorXd magnitude = U_.cwiseAbs() * e.cwiseAbs();  // |U|·|ê|, for the round-off
    // Each bond's error e_b; the largest t lies in [max(t − e), max(t + e)], the threshold τ = t/(1 + kTie).
    std::vector<double>& error = load_error_;
    error.assign(static_cast<size_t>(bonds_), 0.0);
    double top_low = 0, top_high = 0;
    for (long b = 0; b < bonds_; ++b) {
      if (!alive_[static_cast<size_t>(b)]) continue;
      const auto& sp = springs_[static_cast<size_t>(b)];
      double first_order = w_.row(b).dot(de.transpose()), round_off = sp.strain.cwiseAbs().dot(e.cwiseAbs());
      for (int p = 0; p < sp.count; ++p) {
        const int r = dof_[static_cast<size_t>(sp.particle[p])];
        if (r < 0) continue;
        first_order -= sp.gradient[p].dot(delta.segment<3>(r));
        round_off += sp.gradient[p].cwiseAbs().dot(magnitude.segment<3>(r));
      }
      const double eb = (2 * std::abs(first_order) + kRoundOff * round_off) / system_.bonds[static_cast<size_t>(b)].rest_length;
      error[static_cast<size_t>(b)] = eb;
      top_low = std::max(top_low, t[static_cast<size_t>(b)] - eb);
      top_high = std::max(top_high, t[static_cast<size_t>(b)] + eb);
    }
    const double tau_low = top_low / (1 + kTie), tau_high = top_high / (1 + kTie);
    // Certain: every bond wholly in the tie set (t − e ≥ τ_high) or wholly out (t + e < τ_low).
    out.decided = true;
    double runner_up = 0;
    for (long b = 0; b < bonds_; ++b) {
      if (!alive_[static_cast<size_t>(b)]) continue;
      const double tb = t[static_cast<size_t>(b)], eb = error[static_cast<size_t>(b)];
      if (tb * (1 + kTie) < largest) runner_up = std::max(runner_up, tb);
      if (tb - eb >= tau_high || tb + eb < tau_low) continue;
      if (out.decided)
        out.doubt = "bond " + std::to_string(b) + ", strain per unit load " + internal::significant(tb, 10) +
                    " +- " + internal::significant(eb, 3) + ", lies across the tie threshold " +
                    internal::significant(tau_low, 10) + " ... " + internal::significant(tau_high, 10);
      out.decided = false;
    }
    const double chosen = t[static_cast<size_t>(out.bond)];
    if (runner_up > 0) out.gap = chosen / runner_up - 1;
    out.load_error = error[static_cast<size_t>(out.bond)] / chosen;
    return out;
  }

  // The first intact spring of bond b's removal (its angle springs, then itself).
  long first_removal(long b) const {
    for (const long s : angles_of_bond_[static_cast<size_t>(b)])
      if (alive_[static_cast<size_t>(s)]) return s;
    return b;
  }

  // choose(), and when its certificate fails, a fresh factorisation (update route) and then up to
  // kRefinements refinement steps before refusing. *unit_strain and *modulus follow the state.
  Choice certified_choice(long event, double& modulus_now, Vector6* unit_strain) {
    for (int refinements = 0;;) {
      const Choice choice = choose(*unit_strain);
      if (choice.bond < 0 || (choice.decided && choice.load_error <= options_.load_tolerance)) return choice;
      if (fresh_ && refinements == kRefinements)
        throw SolverFailure(
            "fracture, event " + std::to_string(event) + ": which bond breaks next cannot be certified " +
            "after a fresh factorisation and " + std::to_string(kRefinements) + " refinement steps: " +
            (choice.decided ? "the load of bond " + std::to_string(choice.bond) + " has a relative error estimate of " +
                                  internal::significant(choice.load_error, 3) + ", above load_tolerance " +
                                  internal::significant(options_.load_tolerance, 3)
                            : choice.doubt) +
            " (the network's stiffness contrast exceeds what double precision resolves here)");
      if (fresh_)
        refine(), ++refinements;
      else
        refresh();
      modulus_now = modulus(C_, unit_strain);
    }
  }

  FractureOptions options_;
  internal::SpringSystem system_;
  internal::UnitScale unit_;
  std::vector<internal::SpringGradient> springs_;
  long bonds_ = 0;
  std::vector<char> alive_, pruned_;
  std::vector<std::vector<long>> angles_of_bond_;
  std::vector<int> spring_count_, dof_;
  int fixed_ = -1, dofs_ = 0;
  double volume_ = 0, force_scale_ = 0, residual_ = 0;
  Eigen::Vector3d m_ = Eigen::Vector3d::UnitX();
  std::unique_ptr<internal::CholmodFactor> factor_;
  Response U_;
  Eigen::Matrix<double, Eigen::Dynamic, 6> w_;
  // Per bond, reused each event: the strain per unit load and its error estimate.
  std::vector<double> strain_per_load_, load_error_;
  Response residual_force_;  // R = Ξ − H·U of the current U, from the springs
  bool fresh_ = false;       // the factor and U are a fresh factorisation's (no modification since)
  long refreshes_ = 0, refinements_ = 0;
  long first_removal_ = -1;  // the spring whose H⁻¹g choose() solved, and that solution
  Eigen::VectorXd first_solved_;
  Matrix6d C_ = Matrix6d::Zero();
  int rattlers_ = 0;
  long refactorizations_ = 0, factor_nonzeros_ = 0, removed_in_event_ = 0;
  double initial_modulus_ = 0;  // along m, natural units
  double to_user_ = 1;          // C and stress: natural → user units
};

// The intact state: factor, response, C and the initial modulus, each checked.
void Fracture::start(FractureResult& result, Vector6* unit_strain) {
  result.min_gap = std::numeric_limits<double>::infinity();
  m_ = unit_direction(options_.direction);
  result.direction = m_;
  result.load = options_.load;
  result.route = options_.route == FractureRoute::refactorize ? FractureRoute::refactorize : FractureRoute::update;
  factorize();
  measure();
  if (residual_ > options_.residual_tolerance)
    throw SolverFailure("fracture: the intact network's relaxed response has a residual force of " +
                        internal::significant(residual_, 3) + ", above " +
                        internal::significant(options_.residual_tolerance, 3));
  initial_modulus_ = modulus(C_, unit_strain);
  if (!(initial_modulus_ > 0))
    throw UnstableLattice("fracture: the intact network has no stiffness along the load direction");
  result.initial_C = C_ * to_user_;
  result.initial_modulus = initial_modulus_ * to_user_;
}

// A state whose residual has drifted past residual_tolerance starts afresh, once.
void Fracture::keep_residual(long event) {
  if (residual_ <= options_.residual_tolerance) return;
  factorize();
  measure();
  if (residual_ > options_.residual_tolerance)
    throw SolverFailure("fracture, event " + std::to_string(event) + ": the relaxed response " +
                        "has a residual force of " + internal::significant(residual_, 3) +
                        " even after a new factorisation (limit " +
                        internal::significant(options_.residual_tolerance, 3) + ")");
}

// Whether the run ends before event `event`, whose state has the modulus `now` along m.
bool Fracture::stops(long event, double now, FractureResult& result) const {
  if (now < options_.stop_fraction * initial_modulus_)
    result.stop_reason = FractureStop::modulus;
  else if (event >= options_.max_breaks)
    result.stop_reason = FractureStop::max_breaks;
  else if (options_.stop_rule == FractureStopRule::peak && past_peak(result, now * to_user_, options_))
    result.stop_reason = FractureStop::past_peak;
  else
    return false;
  return true;
}

// The event of `choice` as read from the state before the break (modulus `now`, natural units).
FractureEvent Fracture::event_of(long event, const Choice& choice, double now) const {
  FractureEvent e;
  e.event = event;
  e.bond = choice.bond;
  e.i = system_.bonds[static_cast<size_t>(choice.bond)].i;
  e.j = system_.bonds[static_cast<size_t>(choice.bond)].j;
  e.modulus = now * to_user_;
  e.residual = residual_;
  e.load_error = choice.load_error;
  e.gap = choice.gap;
  if (options_.load == FractureLoad::stress) {
    e.load = choice.load * to_user_;
    e.stress_m = e.load;
    e.strain_m = choice.load / now;
  } else {
    e.load = choice.load;
    e.strain_m = choice.load;
    e.stress_m = choice.load * now * to_user_;
  }
  return e;
}

// Bond b's angle springs, then b; each removal keeps U current, and one pass over the springs
// afterwards gives the new w, C and residual. False when a removal would leave H indefinite.
bool Fracture::break_bond(long b, bool update) {
  removed_in_event_ = 0;
  std::vector<long> removal = angles_of_bond_[static_cast<size_t>(b)];
  removal.push_back(b);
  for (const long s : removal) {
    if (!alive_[static_cast<size_t>(s)]) continue;
    const Eigen::VectorXd* solved = s == first_removal_ ? &first_solved_ : nullptr;
    first_removal_ = -1;  // valid only until the factor changes
    if (!remove(static_cast<size_t>(s), update, solved)) return false;
  }
  measure();
  return true;
}

FractureResult Fracture::run() {
  const auto start_time = Clock::now();
  FractureResult result;
  Vector6 unit_strain;
  start(result, &unit_strain);
  const bool update = result.route == FractureRoute::update;  // as start() resolved `automatic`
  result.setup_seconds = seconds_since(start_time);
  const auto events_start = Clock::now();

  for (long event = 0;; ++event) {
    internal::throw_if_interrupted(options_.interrupt, "fracture");
    keep_residual(event);
    result.max_residual = std::max(result.max_residual, residual_);
    double now = modulus(C_, &unit_strain);
    if (stops(event, now, result)) break;
    // The bond reaching ε_c first, certified (the header of this file), else refreshed/refused.
    const Choice choice = certified_choice(event, now, &unit_strain);
    if (choice.bond < 0) {
      result.stop_reason = FractureStop::no_bond_in_tension;
      break;
    }
    FractureEvent e = event_of(event, choice, now);
    result.max_load_error = std::max(result.max_load_error, choice.load_error);
    result.min_gap = std::min(result.min_gap, choice.gap);
    if (!break_bond(choice.bond, update)) {
      result.stop_reason = FractureStop::lost_definiteness;
      break;
    }
    e.springs_removed = removed_in_event_;
    e.rattlers = rattlers_;
    result.events.push_back(e);
    result.broken_bonds.push_back(choice.bond);
    if (e.stress_m > result.strength) {
      result.strength = e.stress_m;
      result.peak_event = event;
      result.strain_at_peak = e.strain_m;
    }
    if (options_.progress && (event + 1) % 100 == 0)
      options_.progress("fracture: " + std::to_string(event + 1) + " breaks, modulus " +
                        internal::significant(now / initial_modulus_, 4) + " of the initial, " +
                        std::to_string(rattlers_) + " rattlers");
  }
  result.event_seconds = seconds_since(events_start);
  result.final_C = C_ * to_user_;
  Vector6 ignored;
  result.final_modulus = modulus(C_, &ignored) * to_user_;
  result.rattlers = rattlers_;
  result.refactorizations = refactorizations_;
  result.refreshes = refreshes_;
  result.refinements = refinements_;
  result.factor_nonzeros = factor_nonzeros_;
  result.wall_seconds = seconds_since(start_time);
  return result;
}

}  // namespace

using internal::name_of;
using internal::value_of;

const char* to_string(FractureLoad value) { return name_of(kLoads, value); }
const char* to_string(FractureRoute value) { return name_of(kRoutes, value); }
bool from_string(const std::string& text, FractureLoad* value) { return value_of(kLoads, text, value); }
bool from_string(const std::string& text, FractureRoute* value) { return value_of(kRoutes, text, value); }
const char* to_string(FractureStopRule value) { return name_of(kStopRules, value); }
bool from_string(const std::string& text, FractureStopRule* value) { return value_of(kStopRules, text, value); }
template <>
std::vector<std::string> names_of<FractureLoad>() { return internal::names_in(kLoads); }
template <>
std::vector<std::string> names_of<FractureRoute>() { return internal::names_in(kRoutes); }
template <>
std::vector<std::string> names_of<FractureStopRule>() { return internal::names_in(kStopRules); }

const char* to_string(FractureStop value) { return name_of(kStops, value); }
bool from_string(const std::string& text, FractureStop* value) { return value_of(kStops, text, value); }

bool fracture_failed(FractureStop stop_reason) {
  return stop_reason == FractureStop::modulus || stop_reason == FractureStop::no_bond_in_tension;
}

bool FractureOptions::is_valid(std::string* why) const {
  auto fail = [why](const std::string& text) {
    if (why) *why = text;
    return false;
  };
  if (!direction.allFinite() || (direction.array() == 0.0).all())
    return fail("direction is " + internal::significant(direction.x(), 6) + "," +
                internal::significant(direction.y(), 6) + "," + internal::significant(direction.z(), 6) +
                ": allowed is any finite nonzero vector");
  if (!(break_strain > 0 && break_strain < 1))
    return fail("break_strain = " + internal::significant(break_strain, 6) + " is out of range: allowed is 0 < break_strain < 1");
  if (!(stop_fraction > 0 && stop_fraction < 1))
    return fail("stop_fraction = " + internal::significant(stop_fraction, 6) + " is out of range: allowed is 0 < stop_fraction < 1");
  if (max_breaks < 1)
    return fail("max_breaks = " + std::to_string(max_breaks) + " is out of range: allowed is >= 1");
  if (!(load_tolerance > 0 && load_tolerance < 1e-2))
    return fail("load_tolerance = " + internal::significant(load_tolerance, 6) +
                " is out of range: allowed is 0 < load_tolerance < 0.01");
  if (!(residual_tolerance > 0 && residual_tolerance < 1))
    return fail("residual_tolerance = " + internal::significant(residual_tolerance, 6) +
                " is out of range: allowed is 0 < residual_tolerance < 1");
  if (stop_rule != FractureStopRule::failure && stop_rule != FractureStopRule::peak)
    return fail("stop_rule = " + std::to_string(static_cast<int>(stop_rule)) + " is not a rule: allowed is failure or peak");
  if (!(peak_modulus_fraction > 0 && peak_modulus_fraction < 1))
    return fail("peak_modulus_fraction = " + internal::significant(peak_modulus_fraction, 6) +
                " is out of range: allowed is 0 < peak_modulus_fraction < 1");
  if (!(peak_stress_fraction > 0 && peak_stress_fraction < 1))
    return fail("peak_stress_fraction = " + internal::significant(peak_stress_fraction, 6) +
                " is out of range: allowed is 0 < peak_stress_fraction < 1");
  if (peak_window < 1)
    return fail("peak_window = " + std::to_string(peak_window) + " is out of range: allowed is >= 1");
  return true;
}

FractureResult quasi_static_fracture(const Network& network, const FractureOptions& options) {
  std::string why;
  if (!options.is_valid(&why)) throw InvalidInput(why);
  validate(network);
  if (network.bonds().empty()) throw InvalidInput("fracture: the network has no bonds to break");
  Fracture fracture(network, options);
  return fracture.run();
}

}  // namespace qrl
