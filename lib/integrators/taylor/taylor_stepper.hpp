#pragma once
// Taylor series integration (TSI) stepper, conforming to the Stepper contract of
// integrators/stepper.hpp (same shape as rk::EmbeddedStepper).
//
// One step from (t, x) in mode m:
//   1. the tape of m (recorded once per mode, taylor_system.hpp) is expanded at (t, x): the
//      normalised coefficients X_i(k) = x_i^(k)/k!, k = 0..K, of every state — one "Taylor
//      evaluation" (counted in IntegratorCounters::rhs_evaluations);
//   2. the step size comes from the last two coefficients (below), capped by h_max and
//      StepControl::max_step_s;
//   3. x_new = Σ_k X(k) h^k by Horner. dense() and state_at() evaluate the same polynomial, so
//      they are exact to the method's accuracy anywhere in the step, without new evaluations.
// Step size, per tolerance block b (TaylorOptions::block_norms, default: all position components
// form one block, all velocity components another, mass and other components are their own;
// tol_b = atol_b + rtol·‖x_b‖∞, |X_b(k)| = ‖X_b(k)‖∞ — so a component crossing zero does not
// force tiny steps; block_norms = false gives tol_i = atol_i + rtol·|x_i| per component):
//   * jorba_zou (default; Jorba & Zou 2005 §3.3):
//       h = safety · min_b min( (tol_b/|X_b(K−1)|)^{1/(K−1)}, (tol_b/|X_b(K)|)^{1/K} )
//   * scott_martini (the rule of Petrovic-T's code and VandenBroeck eq. 6.1, docs/model.md §14):
//     per block, the fixed point h = (tol_b / (|X_b(K−1)| + h|X_b(K)|))^{1/(K−1)}
//     (relative change < 1e-6), then h = safety · min_b h_b.
//   The estimate is a-priori (as in the sources); safety = StepControl::safety; h is capped by
//   h_max and StepControl::max_step_s. Top coefficients that underflowed to 0 at high orders
//   are not taken for a series that ends: the rule then uses the last normal orders
//   (underflowed_top()).
// Optional a-posteriori check (TaylorOptions::step_check = defect): the defect of the step's
// polynomial p at its end, δ = p'(h) − f(t + h, p(h)) (one double RHS call), estimates the local
// error: the remainder of a degree-K Taylor polynomial is R(τ) ≈ X(K+1) τ^{K+1}, so
// δ ≈ −(K+1) X(K+1) h^K and |x(t+h) − p(h)| ≈ h|δ|/(K+1) =: e, per tolerance block as above. A
// step with e_b > tol_b for some block is rejected (counted) and retaken from the same
// expansion — no new Taylor evaluation — with h ← h·max(min_shrink, safety·(tol/e)^{1/(K+1)}).
// It catches what the last two coefficients do not show, e.g. coefficients that vanish or happen
// to be small at the expansion point (sin(t²) about t = 0: tests/taylor/stepper_test.cpp). On the
// bundled scenarios it accepts every a-priori step (V2 at order 20; the 10-year low-thrust case
// at orders 10–25, tolerances 1e-8…1e-12: 0 rejections), at one RHS call per step.
// Defect terms within 64 ulp of |p'| + |f| count as 0 (round-off).
// Start from rest (V_G = 0 exactly on the pad, |V_G| = √(V_G·V_G) with a double zero): the
// expansion is exact — the one-sided series τ^m √u of a square root of an even-order zero
// (taylor_tape.hpp), computed by a few extra sweeps at that one expansion point (counted in
// rhs_evaluations as whole-expansion equivalents). The solution's series about t0 = 0 then has
// the radius of the dynamics, not of the kink. Later expansion points t0 > 0 carry the
// round-off of the state, so V_G passes ≈ 1e-14 m/s from 0 near t = 0 and √ has a complex
// branch-point pair there, at distance ≈ t0 from the expansion point; its weight is
// O(|δV_G|²) ≈ 1e-28, and the rule on the last two coefficients sees it only as a mild limit
// h ≲ (tol/δ²)^{1/K}·t0. On V2 it does not bind: steps.csv shows the first steps as long as the
// later ones (order 10 at 1e-10: 4.8 s from the pad, then 4.5 s; orders 20/30 at 1e-12/1e-14
// reach the first event, 5.6 s, in one step).
// Last resort (TaylorOptions::startup_step_s): where no series exists at all (√ of an odd-order
// zero, x/0, 0^α), one classical RK4 step with the double RHS, then TSI resumes.
// Order: fixed by the user (1…max_order) or auto, K = ceil(−½ ln ε) + 1 with ε = rtol (Jorba & Zou
// 2005 eq. 3.8; ε = the smallest absolute tolerance if rtol = 0).
// Re-expansion is skipped when step() is called again from exactly the same (t, x, mode) as the
// last expansion (a driver shortening a step to land on an event costs no new evaluation).
// Compensated summation (on by default): the rounding error of x + Δ is carried into the next
// step when it continues exactly from this step's end, so round-off does not random-walk over
// many steps (it matters for 100-period Kepler at tol 1e-15). reset() drops it.
//
// Failure: if the expansion hits an exact zero divisor / √0 / zero power base (see
// taylor_tape.hpp), or produces NaN/Inf, step() returns StepStatus::non_finite and
// last_taylor_status()/last_failed_node() say why — never a silent NaN state.
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "core/error_free.hpp"
#include "integrators/rk/classical_rk4.hpp"
#include "integrators/stepper.hpp"
#include "integrators/taylor/taylor_system.hpp"
#include "ode/hybrid_system.hpp"

namespace trajopt::taylor {

using integrators::IntegratorCounters;
using integrators::StepControl;
using integrators::StepStatus;
using integrators::ToleranceSettings;


using integrators::StepCheck;
using integrators::StepSizeRule;

struct TaylorOptions {
  int order = 20;        // 1…max_order; 0 = auto from the tolerance
  StepSizeRule rule = StepSizeRule::jorba_zou;
  bool compensated_summation = true;
  // true: position and velocity components are each one tolerance block, measured with the max
  // norm (tol = atol + rtol·‖x_block‖∞ against ‖X_block(k)‖∞); false: every component alone.
  bool block_norms = true;
  // Last resort only. > 0: where the expansion point has no Taylor series even one-sidedly
  // (√ of an odd-order zero such as √t at 0, x/0, 0^α), take one classical RK4 step of this size
  // (≤ h_max) with the double RHS, then resume TSI (5 RHS calls, counted in rhs_evaluations;
  // accuracy of that step only O(h^{3/2}) for √t-type kinks). 0: report StepStatus::non_finite.
  // A start from rest with |V_G| = √(V_G·V_G), V_G = 0, does NOT need it (one-sided series).
  double startup_step_s = 1e-3;
  // Orders 0..L of the polynomial also in long double (TaylorTape::expand_extended), their bits
  // below a double's added in the compensated sum: the rounding of X(1)…X(L), repeated from step
  // to step on a periodic orbit, otherwise limits tolerances near round-off. −1 = auto: 6 when
  // rtol < 1e-14 (it costs ≈ ((L+1)/(K+1))² of an expansion, in long double), else 0 (off).
  // Kepler, 100 periods at rtol 1e-15/1e-16, orders 18, 20, 22–26: position error 4.5e-12 at order 25
  // without, ≤ 5.2e-13 with L = 6 (L = 3: 1.6e-12, L = 4: up to 1.9e-12).
  int extended_low_orders = -1;
  // A-posteriori check of every step (header comment): none, or the defect at the step end.
  StepCheck step_check = StepCheck::none;
  // Expand with compiled kernels (compiled_kernel.hpp; the same coefficients, about twice as fast
  // at low orders, each tape compiled once per machine by the system C++ compiler).
  bool compiled = false;
  static constexpr int max_order = integrators::max_tsi_order;  // the scenario accepts 1..max_order
};

// K = ceil(−½ ln ε) + 1 (Jorba & Zou 2005), at least 2.
inline int auto_order(double eps) {
  if (!(eps > 0.0)) eps = std::numeric_limits<double>::epsilon();
  const int k = static_cast<int>(std::ceil(-0.5 * std::log(eps))) + 1;
  return std::clamp(k, 2, TaylorOptions::max_order);
}

template <ode::HybridSystem Sys>
class TaylorStepper {
 public:
  static constexpr int N = Sys::N;
  using State = Eigen::Matrix<double, N, 1>;
  using Mode = typename Sys::Mode;

  explicit TaylorStepper(const ToleranceSettings& tol = {}, const StepControl& ctl = {},
                         const TaylorOptions& opt = {})
      : tol_(tol), ctl_(ctl), opt_(opt), system_(1) {
    double min_atol = std::numeric_limits<double>::infinity();
    int pos_block = -1, vel_block = -1;
    for (int i = 0; i < N; ++i) {
      const ode::StateKind kind = Sys::state_kinds[static_cast<std::size_t>(i)];
      double atol = tol.atol_other;
      int* shared = nullptr;
      switch (kind) {
        case ode::StateKind::position: atol = tol.atol_position_m; shared = opt.block_norms ? &pos_block : nullptr; break;
        case ode::StateKind::velocity: atol = tol.atol_velocity_mps; shared = opt.block_norms ? &vel_block : nullptr; break;
        case ode::StateKind::mass: atol = tol.atol_mass_kg; break;
        default: break;
      }
      int b = num_blocks_;
      if (shared != nullptr && *shared >= 0) b = *shared;
      else {
        ++num_blocks_;
        if (shared != nullptr) *shared = b;
      }
      block_[static_cast<std::size_t>(i)] = b;
      block_atol_[static_cast<std::size_t>(b)] = atol;
      min_atol = std::min(min_atol, atol);
    }
    order_ = opt.order > 0 ? std::min(opt.order, TaylorOptions::max_order)
                           : auto_order(tol.rtol > 0.0 ? tol.rtol : min_atol);
    ext_L_ = opt.extended_low_orders >= 0 ? opt.extended_low_orders : (tol.rtol < 1e-14 ? 6 : 0);
    ext_L_ = std::min(ext_L_, order_);
    system_.set_order(order_);
  }

  // h0 is not needed (the step size comes from the coefficients); drops the expansion cache and
  // the summation compensation.
  void reset(double /*t0*/, const State& /*x0*/, double /*h0*/) {
    have_expansion_ = false;
    comp_valid_ = false;
    restart_ok_ = false;
    comp_start_.setZero();
  }

  StepStatus step(const Sys& sys, const Mode& m, double t, const State& x, double h_max,
                  double& h_taken, State& x_new) {
    h_taken = 0.0;
    if (!(h_max > 0.0)) return StepStatus::step_underflow;
    if (counters_.steps >= ctl_.max_steps) return StepStatus::max_steps;
    // The rounding error carried with the start state: that of the previous step's end when this
    // step continues it exactly, the same as before when the last step is re-taken from its start.
    State e_in = State::Zero();
    if (opt_.compensated_summation && comp_valid_) {
      if (t == t_end_ && x == x_end_) e_in = comp_;
      else if (t == t0_ && x == x0_ && restart_ok_) e_in = comp_start_;
    }
    if (const StepStatus s = expand(sys, m, t, x, e_in); s != StepStatus::ok) {
      if (opt_.startup_step_s > 0.0 && no_series_here(status_)) return startup_step(sys, m, t, x, h_max, h_taken, x_new);
      return s;
    }
    startup_ = false;

    double h = std::min({step_size(x), h_max, ctl_.max_step_s});
    if (h < ctl_.min_step_s && h < h_max) return StepStatus::step_underflow;
    // Take the step the driver's clock will record: with h' = fl(t + h) − t (exact), t + h' is
    // exact, so the states are not advanced by a time that differs from the clock by the
    // accumulated rounding of t (≈ √steps · ulp(t): 1e-12 relative over 100 Kepler periods).
    if (const double hr = (t + h) - t; hr > 0.0 && hr <= h_max) h = hr;

    const int K = order_;
    State e_out;
    for (int attempt = 0;; ++attempt) {
      evaluate(h, e_in, x_new, e_out);
      if (!x_new.allFinite()) return StepStatus::non_finite;
      if (opt_.step_check == StepCheck::none) break;
      const double ratio = defect_ratio(sys, m, t, h, x, x_new);
      if (!(ratio > 1.0)) break;  // accepted (a NaN defect is left to the state check above)
      ++counters_.rejected_steps;
      if (attempt >= 50) return StepStatus::step_underflow;
      h *= std::max(ctl_.min_shrink, ctl_.safety * std::pow(ratio, -1.0 / (K + 1)));
      if (const double hr = (t + h) - t; hr > 0.0) h = hr;
      if (h < ctl_.min_step_s) return StepStatus::step_underflow;
    }
    comp_valid_ = opt_.compensated_summation;
    restart_ok_ = true;
    comp_start_ = e_in;
    comp_ = e_out;
    t_end_ = t + h;
    x_end_ = x_new;
    h_ = h;
    h_taken = h;
    ++counters_.steps;
    return StepStatus::ok;
  }

  // The Taylor polynomial of the last step at t (t is not clamped: the polynomial is valid
  // within its radius of convergence; the driver asks only inside [t0, t0 + h]).
  void dense(double t, State& x) const {
    const double dt = t - t0_;
    if (startup_) {
      // cubic Hermite on (x0, f0, x1, f1) of the RK4 start-up step (Hairer I §II.6)
      const double th = dt / h_, th1 = th - 1.0;
      x = (1.0 - th) * x0_ + th * x_end_ +
          (th * th1) * ((1.0 - 2.0 * th) * (x_end_ - x0_) + (th1 * h_) * rk_[0] + (th * h_) * rk_[4]);
      return;
    }
    for (int i = 0; i < N; ++i) x[i] = TaylorTape::horner(tape_->state_series(i), order_, dt) + comp_start_[i];
  }

  StepStatus state_at(const Sys& sys, const Mode& m, double t, State& x) {
    if (tape_ == nullptr) return StepStatus::non_finite;
    if (t == t_end_) {
      x = x_end_;
      return StepStatus::ok;
    }
    if (startup_) {
      // one RK4 step of size t − t0 from the start-up step's start (k1 reused)
      rk4(sys, m, t0_, x0_, t - t0_, x, true);
      return x.allFinite() ? StepStatus::ok : StepStatus::non_finite;
    }
    dense(t, x);
    return x.allFinite() ? StepStatus::ok : StepStatus::non_finite;
  }

  // Switching function g_i of the last step's mode at t, from its own Taylor polynomial
  // (no RHS evaluation). Computes the top order of all nodes on first use after a step.
  // Not available after an RK4 start-up step (returns NaN): use sys.switching on state_at().
  double switching_at(int i, double t) {
    if (startup_) return std::numeric_limits<double>::quiet_NaN();
    if (!tape_->complete_to_order_K()) tape_->complete();
    return TaylorTape::horner(tape_->observed_series(i), order_, t - t0_);
  }

  const IntegratorCounters& counters() const { return counters_; }
  void clear_counters() { counters_.clear(); }

  int order() const { return order_; }
  std::int64_t startup_steps() const { return startup_steps_; }
  double suggested_step() const { return h_; }
  double last_step_start() const { return t0_; }
  double last_step_size() const { return h_; }
  TaylorStatus last_taylor_status() const { return status_; }
  std::int32_t last_failed_node() const { return tape_ != nullptr ? tape_->failed_node() : -1; }
  // The last expansion (coefficients of every node), or null before the first step.
  const TaylorTape* last_expansion() const { return tape_; }
  // The TaylorSystem in use: the stepper's own, or the one lent by attach().
  TaylorSystem<Sys>& taylor_system() { return ext_ != nullptr ? *ext_ : system_; }

  // Use `shared` (kept across propagations, e.g. thread_tape_cache()) instead of the own
  // TaylorSystem: its order is set to this stepper's and its tapes are unbound (taylor_system.hpp:
  // identical tapes are re-used by content, never by the Sys address). The caller keeps `shared`
  // alive and unused by anyone else until detach() or the stepper's destruction.
  void attach(TaylorSystem<Sys>& shared) {
    if (shared.order() != order_) shared.set_order(order_);
    shared.unbind();
    ext_ = &shared;
    tape_ = nullptr;
    have_expansion_ = false;
  }
  void detach() {
    ext_ = nullptr;
    tape_ = nullptr;
    have_expansion_ = false;
  }
  const ToleranceSettings& tolerances() const { return tol_; }
  const StepControl& control() const { return ctl_; }
  const TaylorOptions& options() const { return opt_; }

 private:
  // x_new = p(h) for every state (the step's polynomial), with the compensated summation's
  // rounding error of the result in e_out (header comment). All states advance together, order by
  // order (N independent Horner chains in flight instead of one at a time; the arithmetic of each
  // state is that of TaylorTape::horner and the compensated steps below).
  void evaluate(double h, const State& e_in, State& x_new, State& e_out) const {
    const int K = order_;
    std::array<const double*, N> c{};
    std::array<double, N> sh{}, r{};
    for (int i = 0; i < N; ++i) {
      c[i] = tape_->state_series(i);
      sh[i] = c[i][K];
    }
    // plain Horner steps k = K−1 … k_low, all states at once
    auto horner_down_to = [&](int k_low) {
      for (int k = K - 1; k >= k_low; --k) {
#pragma GCC unroll 16
        for (int i = 0; i < N; ++i) sh[i] = sh[i] * h + c[i][k];
      }
    };
    if (!opt_.compensated_summation) {
      horner_down_to(0);
      for (int i = 0; i < N; ++i) {
        x_new[i] = sh[i];
        e_out[i] = 0.0;
      }
      return;
    }
    // Plain Horner for the small high-order terms, then compensated Horner steps (exact
    // TwoProduct and TwoSum, core/error_free.hpp) for the terms k ≤ 2 and the start value, whose
    // rounding errors are of the size of an ulp of x; the carried error of x is added last.
    const int kc = std::min(K, 2);
    horner_down_to(kc);
    for (int k = kc - 1; k >= 0; --k)
#pragma GCC unroll 16
      for (int i = 0; i < N; ++i) {
        const double p = sh[i] * h;
        const double sn = p + c[i][k];
        r[i] = r[i] * h + (two_product_error(sh[i], h, p) + two_sum_error(p, c[i][k], sn));
        sh[i] = sn;
      }
    for (int i = 0; i < N; ++i) {
      if (ext_ok_) {
        // the bits of X(1)..X(L) below the double coefficients, from the extended expansion
        const long double* cl = tape_->extended_state_series(i);
        double lo = 0.0;
        for (int k = ext_L_; k >= 1; --k) lo = (lo + static_cast<double>(cl[k] - static_cast<long double>(c[i][k]))) * h;
        r[i] += lo;
      }
      r[i] += e_in[i];
      const double xs = sh[i] + r[i];
      e_out[i] = two_sum_error(sh[i], r[i], xs);
      x_new[i] = xs;
    }
  }

  // max over tolerance blocks of e_b / tol_b, e = h|p'(h) − f(t + h, p(h))|/(K+1) (header comment).
  double defect_ratio(const Sys& sys, const Mode& m, double t, double h, const State& x, const State& x_new) {
    const int K = order_;
    State f;
    sys.rhs(t + h, x_new.data(), f.data(), m);
    ++counters_.rhs_evaluations;
    std::array<double, N> scale{}, err{};
    for (int i = 0; i < N; ++i) {
      const double* c = tape_->state_series(i);
      double d = K * c[K];  // p'(h) by Horner on k·X(k)
      for (int k = K - 1; k >= 1; --k) d = d * h + k * c[k];
      const auto b = static_cast<std::size_t>(block_[static_cast<std::size_t>(i)]);
      scale[b] = std::max({scale[b], std::abs(x[i]), std::abs(x_new[i])});
      double delta = std::abs(d - f[i]);
      if (delta <= 64.0 * std::numeric_limits<double>::epsilon() * (std::abs(d) + std::abs(f[i]))) delta = 0.0;
      err[b] = std::max(err[b], h * delta / (K + 1));
    }
    double ratio = 0.0;
    for (int b = 0; b < num_blocks_; ++b) {
      const auto bi = static_cast<std::size_t>(b);
      ratio = std::max(ratio, err[bi] / (block_atol_[bi] + tol_.rtol * scale[bi]));
    }
    return ratio;
  }

  static bool no_series_here(TaylorStatus s) {
    return s == TaylorStatus::zero_sqrt || s == TaylorStatus::zero_divisor || s == TaylorStatus::zero_pow_base;
  }

  // Classical RK4 with the double RHS; rk_[0] must hold f(t, x) when reuse_k1.
  void rk4(const Sys& sys, const Mode& m, double t, const State& x, double h, State& out, bool reuse_k1) {
    if (!reuse_k1) sys.rhs(t, x.data(), rk_[0].data(), m);
    State y;
    integrators::rk::classical_rk4(sys, m, t, x, h, rk_[0], rk_[1], rk_[2], rk_[3], y, out);
    counters_.rhs_evaluations += reuse_k1 ? 3 : 4;
  }

  // Start-up where the expansion point has no Taylor series (e.g. |V_G| = √(V_G·V_G) on the pad,
  // V_G = 0 exactly): one RK4 step of min(startup_step_s, h_max) with the double RHS — the
  // solution is smooth for t > t0, only its series about t0 is not computable — after which
  // TSI resumes. Its step-size rule then sees the near-singularity through the coefficients and
  // keeps the next steps of the order of the distance to it.
  StepStatus startup_step(const Sys& sys, const Mode& m, double t, const State& x, double h_max, double& h_taken,
                          State& x_new) {
    double h = std::min(opt_.startup_step_s, h_max);
    if (const double hr = (t + h) - t; hr > 0.0 && hr <= h_max) h = hr;
    rk4(sys, m, t, x, h, x_new, false);
    if (!x_new.allFinite()) return StepStatus::non_finite;
    sys.rhs(t + h, x_new.data(), rk_[4].data(), m);
    ++counters_.rhs_evaluations;
    startup_ = true;
    ++startup_steps_;
    have_expansion_ = false;
    comp_valid_ = false;
    restart_ok_ = false;
    comp_start_.setZero();
    t0_ = t;
    x0_ = x;
    h_ = h;
    t_end_ = t + h;
    x_end_ = x_new;
    h_taken = h;
    ++counters_.steps;
    return StepStatus::ok;
  }

  StepStatus expand(const Sys& sys, const Mode& m, double t, const State& x, const State& e_in) {
    TaylorTape& tape = taylor_system().tape_for(sys, m);
    if (opt_.compiled) tape.set_compiled(true);
    if (have_expansion_ && &tape == tape_ && t == t0_ && x == x0_) return StepStatus::ok;
    tape_ = &tape;
    have_expansion_ = false;
    ext_ok_ = false;
    t0_ = t;
    x0_ = x;
    status_ = tape.expand(t, x.data());
    counters_.rhs_evaluations += 1 + tape.last_extra_expansions();
    if (status_ != TaylorStatus::ok) return StepStatus::non_finite;
    have_expansion_ = true;
    if (ext_L_ > 0) {
      // expanded about the compensated state x + e_in (the state the step continues)
      std::array<long double, N> xl{};
      for (int i = 0; i < N; ++i) xl[static_cast<std::size_t>(i)] = static_cast<long double>(x[i]) + static_cast<long double>(e_in[i]);
      ext_ok_ = tape.expand_extended(ext_L_, t, xl.data()) == TaylorStatus::ok;
    }
    return StepStatus::ok;
  }

  // Step-size rule on the last two coefficients, per tolerance block (see the header comment).
  double step_size(const State& x) const {
    const int K = order_;
    std::array<double, N> scale{}, cK{}, cK1{};
    for (int i = 0; i < N; ++i) {
      const auto b = static_cast<std::size_t>(block_[static_cast<std::size_t>(i)]);
      const double* c = tape_->state_series(i);
      scale[b] = std::max(scale[b], std::abs(x[i]));
      cK[b] = std::max(cK[b], std::abs(c[K]));
      if (K >= 2) cK1[b] = std::max(cK1[b], std::abs(c[K - 1]));
    }
    // A block whose top coefficients underflowed takes the rule at its last normal orders kt.
    std::array<int, N> top{};
    for (int b = 0; b < num_blocks_; ++b) {
      const auto bi = static_cast<std::size_t>(b);
      top[bi] = underflowed_top(b, cK[bi], cK1[bi]);
    }
    double h = std::numeric_limits<double>::infinity();
    if (opt_.rule == StepSizeRule::jorba_zou || K < 2) {
      // min over blocks of (tol_b/|X_b(K−1)|)^{1/(K−1)} = (min_b tol_b/|X_b(K−1)|)^{1/(K−1)}: the
      // root is monotone, so two powers per step whatever the number of blocks
      double q1 = std::numeric_limits<double>::infinity(), q = q1;
      for (int b = 0; b < num_blocks_; ++b) {
        const auto bi = static_cast<std::size_t>(b);
        const double tol = block_atol_[bi] + tol_.rtol * scale[bi];
        if (top[bi] < K) {  // rare: its own exponents
          const int kt = top[bi];
          h = std::min({h, std::pow(tol / block_max(b, kt), 1.0 / kt), std::pow(tol / block_max(b, kt - 1), 1.0 / (kt - 1))});
          continue;
        }
        if (cK1[bi] > 0.0) q1 = std::min(q1, tol / cK1[bi]);
        if (cK[bi] > 0.0) q = std::min(q, tol / cK[bi]);
      }
      if (K >= 2 && q1 < std::numeric_limits<double>::infinity()) h = std::min(h, std::pow(q1, 1.0 / (K - 1)));
      if (q < std::numeric_limits<double>::infinity()) h = std::min(h, std::pow(q, 1.0 / K));
      return ctl_.safety * h;
    }
    for (int b = 0; b < num_blocks_; ++b) {
      const auto bi = static_cast<std::size_t>(b);
      const double tol = block_atol_[bi] + tol_.rtol * scale[bi];
      const int kt = top[bi];
      const double aK = kt < K ? block_max(b, kt) : cK[bi], aK1 = kt < K ? block_max(b, kt - 1) : cK1[bi];
      double hb = std::numeric_limits<double>::infinity();
      if (aK1 > 0.0 || aK > 0.0) {
        // Scott & Martini: |X(K−1)| h^{K−1} + |X(K)| h^K = tol, by fixed-point iteration from
        // the upper bound given by the first term alone (the map is decreasing in h).
        hb = aK1 > 0.0 ? std::pow(tol / aK1, 1.0 / (kt - 1)) : std::pow(tol / aK, 1.0 / kt);
        for (int it = 0; it < 100; ++it) {
          const double hn = std::exp(std::log(tol / (aK1 + hb * aK)) / (kt - 1));
          const bool done = std::abs(hn - hb) <= 1e-6 * hn;
          hb = hn;
          if (done) break;
        }
      }
      h = std::min(h, hb);
    }
    return ctl_.safety * h;
  }

  // max_i∈b |X_i(k)|
  double block_max(int b, int k) const {
    double m = 0.0;
    for (int i = 0; i < N; ++i)
      if (block_[static_cast<std::size_t>(i)] == b) m = std::max(m, std::abs(tape_->state_series(i)[k]));
    return m;
  }

  // Normalised coefficients decay like ρ^−k (ρ: the radius of convergence in seconds): with
  // ρ ≳ 10³ s they fall below the smallest normal double near order 100 and round to 0, and two
  // zero top coefficients would read as a series that ends there (h = ∞: one step to the next
  // event, far beyond ρ, and a diverged state). When the block's top two coefficients are below
  // DBL_MIN and its highest normal one, at order kt ≥ 2, is itself tiny (< 2^−900: a decay into
  // underflow, not a series that really ends, such as a polynomial), the rule uses orders kt and
  // kt − 1 instead — a slightly shorter step than order K would give. Otherwise K.
  int underflowed_top(int b, double aK, double aK1) const {
    const int K = order_;
    constexpr double normal = std::numeric_limits<double>::min();
    if (K < 3 || aK >= normal || aK1 >= normal) return K;
    for (int k = K - 2; k >= 2; --k) {
      const double m = block_max(b, k);
      if (m >= normal) return m < std::ldexp(1.0, -900) ? k : K;
    }
    return K;
  }

  ToleranceSettings tol_;
  StepControl ctl_;
  TaylorOptions opt_;
  TaylorSystem<Sys> system_;
  TaylorSystem<Sys>* ext_ = nullptr;  // attach()
  int order_ = 20;
  int ext_L_ = 0;        // extended low orders in use (TaylorOptions::extended_low_orders)
  bool ext_ok_ = false;  // the last expansion has them
  // tolerance blocks: all position components form one block, all velocity components another
  // (norm-wise, so a component crossing zero does not force tiny steps); mass and other
  // components are blocks of their own.
  std::array<int, N> block_{};
  std::array<double, N> block_atol_{};
  int num_blocks_ = 0;
  IntegratorCounters counters_;

  TaylorTape* tape_ = nullptr;
  TaylorStatus status_ = TaylorStatus::ok;
  bool have_expansion_ = false;
  double t0_ = 0.0, h_ = 0.0;
  State x0_ = State::Zero();
  // compensated summation: comp_ = rounding error of x_end_ (the last x_new); comp_start_ = the
  // compensation that belonged to the last step's start x0_ (dense output adds it).
  bool comp_valid_ = false, restart_ok_ = false;
  // RK4 start-up step (k1..k4, f at the end) and whether the last step was one
  std::array<State, 5> rk_{};
  bool startup_ = false;
  std::int64_t startup_steps_ = 0;
  double t_end_ = std::numeric_limits<double>::quiet_NaN();
  State x_end_ = State::Zero(), comp_ = State::Zero(), comp_start_ = State::Zero();
};

// RAII: lends this thread's thread_tape_cache<Sys>() to `stepper` for the guard's lifetime (if
// no other stepper on this thread holds it; otherwise the stepper keeps its own TaylorSystem).
// Declare it after the stepper, so it is destroyed first.
template <ode::HybridSystem Sys>
class ThreadTapeLease {
 public:
  explicit ThreadTapeLease(TaylorStepper<Sys>& s) : stepper_(s) {
    ThreadTapeCache<Sys>& c = thread_tape_cache<Sys>();
    if (c.in_use) return;
    c.in_use = true;
    held_ = &c;
    s.attach(c.system);
  }
  ~ThreadTapeLease() {
    if (held_ == nullptr) return;
    stepper_.detach();
    held_->system.unbind();
    held_->in_use = false;
  }
  ThreadTapeLease(const ThreadTapeLease&) = delete;
  ThreadTapeLease& operator=(const ThreadTapeLease&) = delete;
  bool attached() const { return held_ != nullptr; }

 private:
  TaylorStepper<Sys>& stepper_;
  ThreadTapeCache<Sys>* held_ = nullptr;
};

}  // namespace trajopt::taylor
