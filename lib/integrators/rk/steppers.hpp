#pragma once
// Explicit Runge–Kutta steppers conforming to the Stepper contract of integrators/stepper.hpp.
//
//   rk::FixedStepper<Sys, Tableau = RK4>      fixed step (min(step_s, h_max)), no error control
//   rk::EmbeddedStepper<Sys, Tableau>         adaptive, Tableau ∈ {RKF45, RKF78, DOPRI87}
//
// Design points:
// * States are Eigen fixed-size vectors on the stack; all stage vectors live in the stepper
//   object, so step(), dense() and state_at() never allocate.
// * Stage loops are unrolled at compile time from the constexpr tableau; zero coefficients
//   generate no code.
// * f(t1, x1) at the end of every accepted step is evaluated once and serves twice: as the
//   end slope of the cubic Hermite dense output, and as k1 of the next step when that step
//   starts from the same (t, x, mode) (checked, so a driver that jumps the state or changes the
//   mode without reset() still gets correct results). Cost per accepted step: `stages` RHS
//   calls; per rejected attempt: `stages − 1`.
// * Dense output: cubic Hermite on (x0, f0, x1, f1) — O(h⁴) local error, C¹ across steps; used
//   for sampling and to *bracket* event roots. state_at() re-steps from the step start with
//   the full method accuracy; the event driver lands on roots with it.
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <concepts>
#include <limits>
#include <type_traits>
#include <utility>

#include "integrators/rk/event_predictor.hpp"
#include "integrators/rk/tableaus.hpp"
#include "integrators/stepper.hpp"
#include "ode/hybrid_system.hpp"

namespace trajopt::integrators::rk {

namespace detail {

template <class Mode>
bool same_mode(const Mode& a, const Mode& b) {
  if constexpr (std::is_empty_v<Mode>) {
    // An empty Mode has one byte that is never written by copies (`struct Mode {}`): comparing
    // it read garbage and missed the k1 cache on most steps (14 instead of 13 RHS calls per
    // RKF7(8) step on Kepler).
    (void)a;
    (void)b;
    return true;
  } else if constexpr (requires { { a == b } -> std::convertible_to<bool>; }) {
    return a == b;
  } else {
    // Mode is trivially copyable (HybridSystem contract); a byte compare is exact and cheap.
    // Padding may make equal modes compare unequal: that only costs one RHS evaluation.
    return std::memcmp(static_cast<const void*>(&a), static_cast<const void*>(&b),
                       sizeof(Mode)) == 0;
  }
}

#if defined(__GNUC__) && !defined(__clang__)
#define TRAJOPT_RK_INLINE inline __attribute__((always_inline))
#define TRAJOPT_RK_SCALAR __attribute__((optimize("no-tree-vectorize", "no-tree-slp-vectorize")))
#define TRAJOPT_RK_FLATTEN __attribute__((flatten)) TRAJOPT_RK_SCALAR
#else
#define TRAJOPT_RK_INLINE inline
#define TRAJOPT_RK_SCALAR
#define TRAJOPT_RK_FLATTEN
#endif

// Compile-time unrolled stage engine for tableau T.
//
// Every linear combination is one fused expression per state component, in the form
//   y_i = x_i + (h·a_I0)·k0_i + (h·a_I2)·k2_i + …   (zero coefficients dropped at compile time)
// summed left to right in tableau order (Boost.odeint's scale_sum form). Why this form:
// * each k_j value is loaded once per combination and the partial sum stays in a register;
// * the stages are a serial dependency chain (stage I needs k_{I−1}); in this form the newest
//   slope enters last with one multiply-add between it and the next RHS call, while the older
//   terms are summed during the previous RHS evaluation (out-of-order execution overlaps them);
//   the form x + h·(Σ a_Ij k_j) would put add, multiply, add on that critical path.
// * no accumulator member: an `acc += a·k_j` per coefficient goes through memory each time.
// (Cost: docs/performance.md §8.)
template <ode::HybridSystem Sys, class T>
class StageEngine {
 public:
  using State = Eigen::Matrix<double, Sys::N, 1>;
  using Mode = typename Sys::Mode;
  static constexpr int S = T::stages;
  static constexpr int N = Sys::N;

  // Weights: 0 = b (order T::order), 1 = bhat (order T::order_low), 2 = b − bhat (error).
  template <int W, std::size_t J>
  static constexpr double weight() {
    if constexpr (W == 0) return T::b[J];
    else if constexpr (W == 1) return T::bhat[J];
    else return T::b[J] - T::bhat[J];
  }

  // k[0] must already hold f(t, x). Fills k[1..S−1] for step size h.
  TRAJOPT_RK_FLATTEN void stages(const Sys& sys, const Mode& m, double t, const State& x, double h) {
    [&]<std::size_t... I>(std::index_sequence<I...>) {
      (stage<I + 1>(sys, m, t, x, h), ...);
    }(std::make_index_sequence<S - 1>{});
  }

  // out = base + Σ_j (h·w_j) k_j (W = 0, 1), or out = Σ_j (h·(b_j − bhat_j)) k_j (W = 2, base
  // unused).
  template <int W>
  TRAJOPT_RK_INLINE void combine(const State& base, double h, State& out) const {
    for (int i = 0; i < N; ++i) out[i] = weighted_sum<W>(i, W == 2 ? 0.0 : base[i], h);
  }

  // The error-estimate component i: Σ_j (h·(b_j − bhat_j)) k_j[i].
  TRAJOPT_RK_INLINE double error_component(double h, int i) const { return weighted_sum<2>(i, 0.0, h); }

  std::array<State, S> k;

 private:
  template <std::size_t I>
  TRAJOPT_RK_INLINE void stage(const Sys& sys, const Mode& m, double t, const State& x, double h) {
    for (int i = 0; i < N; ++i) y_[i] = stage_sum<I>(i, x[i], h);
    const double ti = t + T::c[I] * h;
    sys.rhs(ti, y_.data(), k[I].data(), m);
  }

  // acc + Σ_{j<I, a_Ij ≠ 0} (h·a_Ij)·k_j[i], left to right.
  template <std::size_t I, std::size_t J = 0>
  TRAJOPT_RK_INLINE double stage_sum(int i, double acc, double h) const {
    if constexpr (J == I) {
      return acc;
    } else if constexpr (T::a[I][J] != 0.0) {
      return stage_sum<I, J + 1>(i, acc + (h * T::a[I][J]) * k[J][i], h);
    } else {
      return stage_sum<I, J + 1>(i, acc, h);
    }
  }

  // acc + Σ_{j, w_j ≠ 0} (h·w_j)·k_j[i], left to right; W = 2 starts from the first term.
  template <int W, std::size_t J = 0, bool Started = (W != 2)>
  TRAJOPT_RK_INLINE double weighted_sum(int i, double acc, double h) const {
    if constexpr (J == static_cast<std::size_t>(S)) {
      return acc;
    } else if constexpr (weight<W, J>() != 0.0) {
      const double term = (h * weight<W, J>()) * k[J][i];
      if constexpr (Started) return weighted_sum<W, J + 1, true>(i, acc + term, h);
      else return weighted_sum<W, J + 1, true>(i, term, h);
    } else {
      return weighted_sum<W, J + 1, Started>(i, acc, h);
    }
  }

  State y_ = State::Zero();
};

// Shared parts of both steppers: the stage engine, the k1 cache, the step-start/end data for
// dense output and state_at(), counters.
template <ode::HybridSystem Sys, class T>
class RkBase {
 public:
  using State = Eigen::Matrix<double, Sys::N, 1>;
  using Mode = typename Sys::Mode;
  static constexpr int stages = T::stages;
  // State-event prediction and Newton location for the propagation driver (it uses the slopes
  // and state_at() below).
  using event_predictor = EventPredictor<Sys, RkBase>;

  const IntegratorCounters& counters() const { return counters_; }
  void clear_counters() { counters_.clear(); }

  // Cubic Hermite on the last accepted step; t is clamped to [t0, t0 + h].
  void dense(double t, State& x) const {
    if (!(h_ > 0.0)) {
      x = x1_;
      return;
    }
    const double th = std::clamp((t - t0_) / h_, 0.0, 1.0);
    const double th1 = th - 1.0;
    // x(θ) = (1−θ)x0 + θx1 + θ(θ−1)[(1−2θ)(x1−x0) + (θ−1)h f0 + θ h f1]   (Hairer I §II.6)
    x = (1.0 - th) * x0_ + th * x1_ +
        (th * th1) * ((1.0 - 2.0 * th) * (x1_ - x0_) + (th1 * h_) * f0_ + (th * h_) * f1_);
  }

  // Full-accuracy state at t ∈ [t0, t0 + h] of the last step: one step of size t − t0 from the
  // step start (k1 = f0 is reused, so S − 1 RHS calls). Does not change dense() or the cache.
  StepStatus state_at(const Sys& sys, const Mode& m, double t, State& x) {
    const double hp = t - t0_;
    if (hp == 0.0) {
      x = x0_;
      return StepStatus::ok;
    }
    if (hp == h_) {
      x = x1_;
      return StepStatus::ok;
    }
    eng_.k[0] = f0_;
    eng_.stages(sys, m, t0_, x0_, hp);
    counters_.rhs_evaluations += stages - 1;
    if (propagated_ == Propagated::high) eng_.template combine<0>(x0_, hp, x);
    else eng_.template combine<1>(x0_, hp, x);
    return x.allFinite() ? StepStatus::ok : StepStatus::non_finite;
  }

  double last_step_start() const { return t0_; }
  double last_step_size() const { return h_; }
  // f at the start and at the end of the last accepted step (the latter is the next step's k1
  // when it continues from there): the event driver uses them for the slopes of the switching
  // functions and as the base of its short hops, without RHS calls of its own.
  const State& last_start_slope() const { return f0_; }
  const State& last_end_slope() const { return f1_; }

  // Hands f = f(t, x) in mode m (computed by the caller, e.g. the event driver after an event)
  // to the k1 cache, so that the next step from (t, x, m) does not evaluate it again. Call after
  // reset(); replaces the last step's end data, so dense()/state_at() of that step are gone.
  void seed_slope(double t, const State& x, const Mode& m, const State& f) {
    t_cache_ = t;
    x1_ = x;
    f1_ = f;
    mode_cache_ = m;
    cache_valid_ = f.allFinite();
  }
  Propagated propagated() const { return propagated_; }

 protected:
  explicit RkBase(Propagated p) : propagated_(p) {}

  // k1 = f(t, x): from the end-of-last-step cache when the new step continues it exactly.
  bool first_stage(const Sys& sys, const Mode& m, double t, const State& x) {
    const double tol_t = 8.0 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::abs(t));
    if (cache_valid_ && std::abs(t - t_cache_) <= tol_t && x == x1_ && same_mode(m, mode_cache_)) {
      eng_.k[0] = f1_;
    } else {
      sys.rhs(t, x.data(), eng_.k[0].data(), m);
      ++counters_.rhs_evaluations;
    }
    return eng_.k[0].allFinite();
  }

  // Runs the stages for step size h and forms the propagated solution.
  void trial(const Sys& sys, const Mode& m, double t, const State& x, double h, State& x_new) {
    eng_.stages(sys, m, t, x, h);
    counters_.rhs_evaluations += stages - 1;
    if (propagated_ == Propagated::high) eng_.template combine<0>(x, h, x_new);
    else eng_.template combine<1>(x, h, x_new);
  }

  // After acceptance: f(t+h, x_new), dense-output data, k1 cache. False if f1 is not finite.
  bool accept(const Sys& sys, const Mode& m, double t, const State& x, double h,
              const State& x_new) {
    t0_ = t;
    h_ = h;
    x0_ = x;
    f0_ = eng_.k[0];
    x1_ = x_new;
    sys.rhs(t + h, x_new.data(), f1_.data(), m);
    ++counters_.rhs_evaluations;
    t_cache_ = t + h;
    mode_cache_ = m;
    cache_valid_ = f1_.allFinite();
    ++counters_.steps;
    return cache_valid_;
  }

  void invalidate() {
    cache_valid_ = false;
  }

  StageEngine<Sys, T> eng_;
  IntegratorCounters counters_;
  Propagated propagated_;

  // last accepted step
  double t0_ = 0.0;
  double h_ = 0.0;
  State x0_ = State::Zero(), x1_ = State::Zero(), f0_ = State::Zero(), f1_ = State::Zero();
  // k1 cache (f1_ at (t_cache_, x1_, mode_cache_))
  bool cache_valid_ = false;
  double t_cache_ = 0.0;
  Mode mode_cache_{};
};

}  // namespace detail

// Fixed-step explicit RK (RK4 by default; any tableau, e.g. for convergence-order studies of
// the embedded pairs with either weight set). Takes h = min(step_s, h_max).
template <ode::HybridSystem Sys, class Tableau = RK4>
class FixedStepper : public detail::RkBase<Sys, Tableau> {
  using Base = detail::RkBase<Sys, Tableau>;

 public:
  using State = typename Base::State;
  using Mode = typename Base::Mode;
  using tableau = Tableau;

  explicit FixedStepper(double step_s, Propagated which = Tableau::default_propagated)
      : Base(which), step_s_(step_s) {}

  // h0 is ignored (the step is fixed); drops the k1 cache.
  void reset(double /*t0*/, const State& /*x0*/, double /*h0*/) { this->invalidate(); }

  StepStatus step(const Sys& sys, const Mode& m, double t, const State& x, double h_max,
                  double& h_taken, State& x_new) {
    h_taken = 0.0;
    const double h = std::min(step_s_, h_max);
    if (!(h > 0.0)) return StepStatus::step_underflow;
    if (!this->first_stage(sys, m, t, x)) return StepStatus::non_finite;
    this->trial(sys, m, t, x, h, x_new);
    if (!x_new.allFinite()) return StepStatus::non_finite;
    if (!this->accept(sys, m, t, x, h, x_new)) return StepStatus::non_finite;
    h_taken = h;
    return StepStatus::ok;
  }

  double suggested_step() const { return step_s_; }
  double step_size() const { return step_s_; }

 private:
  double step_s_;
};

// Adaptive embedded pair. Error test per component (docs/model.md §14, stepper.hpp):
//   |e_i| ≤ atol_i + rtol·max(|x_i|, |x_new_i|),  e = h Σ (b_j − bhat_j) k_j,
// atol_i from ToleranceSettings by Sys::state_kinds[i]. Controller (elementary, on the max-norm
// ratio r = max_i |e_i|/tol_i):  h_new = h·clamp(safety·r^(−1/(q+1)), min_shrink, max_growth),
// q = T::order_low (the estimate is O(h^(q+1)); erratum VB-14 of docs/model.md §12: 1/8 for
// 8(7)); no growth right after a rejection; h clamped to [min_step_s, max_step_s]. The first
// rejection after reset() may shrink below min_shrink (down to 0.01, see reject_factor()).
// Failures: h below min_step_s needed → step_underflow; NaN/Inf in k1 or (after shrinking to
// min_step_s) in the trial → non_finite. A step with h_max ≤ min_step_s (landing on an event
// that is very close) is taken without error control: its error is negligible.
template <ode::HybridSystem Sys, class Tableau>
class EmbeddedStepper : public detail::RkBase<Sys, Tableau> {
  static_assert(Tableau::order_low > 0, "EmbeddedStepper needs a tableau with embedded weights");
  using Base = detail::RkBase<Sys, Tableau>;

 public:
  using State = typename Base::State;
  using Mode = typename Base::Mode;
  using tableau = Tableau;

  explicit EmbeddedStepper(const ToleranceSettings& tol = {}, const StepControl& ctl = {},
                           Propagated which = Tableau::default_propagated)
      : Base(which), tol_(tol), ctl_(ctl) {
    for (int i = 0; i < Sys::N; ++i) {
      switch (Sys::state_kinds[static_cast<std::size_t>(i)]) {
        case ode::StateKind::position: atol_[i] = tol.atol_position_m; break;
        case ode::StateKind::velocity: atol_[i] = tol.atol_velocity_mps; break;
        case ode::StateKind::mass: atol_[i] = tol.atol_mass_kg; break;
        default: atol_[i] = tol.atol_other; break;
      }
    }
    h_next_ = clamp_h(ctl_.initial_step_s);
  }

  // h0 > 0: next trial step; h0 ≤ 0: StepControl::initial_step_s. Drops the k1 cache.
  void reset(double /*t0*/, const State& /*x0*/, double h0) {
    this->invalidate();
    fresh_ = true;
    h_next_ = clamp_h(h0 > 0.0 ? h0 : ctl_.initial_step_s);
  }

  StepStatus step(const Sys& sys, const Mode& m, double t, const State& x, double h_max,
                  double& h_taken, State& x_new) {
    h_taken = 0.0;
    if (!(h_max > 0.0)) return StepStatus::step_underflow;
    if (!this->first_stage(sys, m, t, x)) return StepStatus::non_finite;

    const bool uncontrolled = h_max <= ctl_.min_step_s;
    const double h_prop = h_next_;
    double h = std::min(h_prop, h_max);
    const bool clipped = h < h_prop;
    bool rejected = false;
    double ratio = 0.0;
    for (;;) {
      this->trial(sys, m, t, x, h, x_new);
      bool finite = x_new.allFinite();
      if (finite && !uncontrolled) {
        ratio = error_ratio(x, h, x_new, finite);
      }
      if (!finite) {
        // NaN/Inf may come from a too-large trial step leaving the model's domain: shrink.
        ++this->counters_.rejected_steps;
        if (uncontrolled || h <= ctl_.min_step_s) return StepStatus::non_finite;
        h = std::max(h * ctl_.min_shrink, ctl_.min_step_s);
        rejected = true;
        continue;
      }
      if (uncontrolled || ratio <= 1.0) break;
      ++this->counters_.rejected_steps;
      const double h_try = h * reject_factor(ratio, rejected);
      rejected = true;
      if (h_try < ctl_.min_step_s) {
        h_next_ = ctl_.min_step_s;
        return StepStatus::step_underflow;
      }
      h = h_try;
    }
    if (!this->accept(sys, m, t, x, h, x_new)) return StepStatus::non_finite;
    fresh_ = false;
    h_taken = h;
    if (!uncontrolled) {
      double f = ratio > 0.0 ? ctl_.safety * std::pow(ratio, -exponent) : ctl_.max_growth;
      f = std::clamp(f, ctl_.min_shrink, ctl_.max_growth);
      if (rejected) f = std::min(f, 1.0);
      double hn = h * f;
      // A step shortened only to land on an event says nothing against the previous proposal.
      if (clipped && !rejected) hn = std::max(hn, h_prop);
      h_next_ = clamp_h(hn);
    }
    return StepStatus::ok;
  }

  // The controller's proposal for the next step (the driver passes it to reset() after events).
  double suggested_step() const { return h_next_; }
  const ToleranceSettings& tolerances() const { return tol_; }
  const StepControl& control() const { return ctl_; }

 private:
  static constexpr double exponent = 1.0 / (Tableau::order_low + 1);

  // max_i |e_i| / (atol_i + rtol·max(|x_i|, |x_new_i|)) in one pass (no temporaries);
  // finite = false if any quotient is NaN/Inf.
  TRAJOPT_RK_INLINE double error_ratio(const State& x, double h, const State& x_new, bool& finite) const {
    double ratio = 0.0;
    bool ok = true;
    for (int i = 0; i < Sys::N; ++i) {
      const double e = std::abs(this->eng_.error_component(h, i));
      const double q = e / (atol_[i] + tol_.rtol * std::max(std::abs(x[i]), std::abs(x_new[i])));
      ok = ok && std::isfinite(q);
      ratio = std::max(ratio, q);
    }
    finite = ok;
    return ratio;
  }
  // Shrink factor after a rejected trial: safety·r^(−1/(q+1)) within [min_shrink, 1], except
  // for the first rejection after reset() (an event): that proposal was made in the old mode,
  // so the shrink limit (a guard against noisy estimates in smooth running) does not apply and
  // the factor is limited to [0.01, 1] only (an ignition can make the first trial's error ratio
  // ~1e5, and the 0.2 limit then costs a second rejection). Other rejection rules (another
  // exponent, an order estimated from two rejected trials) were tried and not adopted: where a
  // step straddles a C_D or atmosphere kink the error is ~binary in h (docs/performance.md §8).
  double reject_factor(double ratio, bool again) const {
    const double f = ctl_.safety * std::pow(ratio, -exponent);
    const double lo = fresh_ && !again ? std::min(0.01, ctl_.min_shrink) : ctl_.min_shrink;
    return std::clamp(f, lo, 1.0);
  }
  double clamp_h(double h) const { return std::clamp(h, ctl_.min_step_s, ctl_.max_step_s); }

  ToleranceSettings tol_;
  StepControl ctl_;
  State atol_ = State::Zero();
  double h_next_ = 1.0;
  bool fresh_ = true;  // no step accepted since the last reset()
};

template <ode::HybridSystem Sys> using RK4Stepper = FixedStepper<Sys, RK4>;
template <ode::HybridSystem Sys> using RKF45Stepper = EmbeddedStepper<Sys, RKF45>;
template <ode::HybridSystem Sys> using RKF78Stepper = EmbeddedStepper<Sys, RKF78>;
template <ode::HybridSystem Sys> using DOPRI87Stepper = EmbeddedStepper<Sys, DOPRI87>;

}  // namespace trajopt::integrators::rk
