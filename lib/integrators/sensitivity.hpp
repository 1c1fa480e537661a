#pragma once
// Forward sensitivities of a finished propagation (docs/formulation.md §9): the derivative of
// the discrete map the caller saw, obtained by replaying it.
//
//   1. The ordinary propagation runs with a Trace as (part of) its observer: every accepted step
//      (start, length, mode) and every event (instant, kind, state and mode before and after).
//   2. replay() runs the same step sequence again with the state as a dual number, one
//      derivative direction per parameter (core/dual.hpp), through the same explicit RK tableau.
//      Each step ends where the recorded one ended (the next step's start or the event), so
//      the result is the derivative of that sequence of steps: smooth in the parameters and
//      free of the noise of finite differences, whose perturbed runs take other steps.
//   * A time event whose instant depends on the parameters (Model::time_event_time) makes the
//     step that ends at it, and the one that starts there, have dual lengths: that moves the
//     endpoint exactly (no separate correction for the time).
//   * A state event g(t, x) = 0 at the recorded root τ: dτ/dp = −(∂g/∂x · ∂x/∂p)/ġ with ġ the
//     derivative along f⁻ (the mode before); f⁻·dτ is added to the state's derivative and the
//     time becomes the dual τ + dτ, so the next step's dual length carries −f⁺·dτ: together the
//     saltation of the sensitivities at a discontinuity of the right-hand side.
//   * Jumps of the state (Model::time_event_jump / state_event_jump) add their own derivative.
// The value part of the state is re-set to the recorded state at every step start and event, so
// the derivatives are those along the trajectory the propagation actually computed.
#include <Eigen/Core>

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "core/dual.hpp"
#include "core/vector_isa.hpp"
#include "integrators/propagate.hpp"
#include "ode/hybrid_system.hpp"

namespace trajopt::integrators {

// Observer that records what the replay needs. Use alone or alongside another observer.
template <ode::HybridSystem Sys>
class Trace {
 public:
  using State = Eigen::Matrix<double, Sys::N, 1>;
  using Mode = typename Sys::Mode;
  struct Node {
    bool event = false;
    double t = 0.0;    // step: its start; event: the instant
    double h = 0.0;    // step: the length the stepper took (a located state event may end it earlier)
    State x = State::Zero(), x_after = State::Zero();  // step: start state; event: before, after
    Mode mode{}, mode_after{};                         // step: its mode; event: before, after
    EventSource source = EventSource::time_event;      // event: time or state event
    int switch_index = -1, direction = 0;              // state event: the located switch
    bool terminate = false;
  };

  void clear() {
    nodes_.clear();
    pending_ = false;
  }
  // false: events only (cheap; no replay is possible then).
  void record_steps(bool on) { steps_ = on; }
  const std::vector<Node>& nodes() const { return nodes_; }

  void step(double t, const State& x, const Mode& m, double h, double /*h_max*/, StepLimit /*limit*/) {
    if (!steps_) return;
    Node n;
    n.t = t;
    n.h = h;
    n.x = x;
    n.mode = m;
    nodes_.push_back(n);
  }
  void sample(double t, const State& x, const Mode& m, SampleKind kind) {
    if (kind == SampleKind::event_before) {
      open_ = Node{};
      open_.event = true;
      open_.t = t;
      open_.x = x;
      open_.mode = m;
      pending_ = true;
      have_kind_ = false;
    } else if (kind == SampleKind::event_after && pending_) {
      open_.x_after = x;
      open_.mode_after = m;
      nodes_.push_back(open_);
      pending_ = false;
    }
  }
  // Several switches may be handled at one instant: the first (the located one) sets the kind.
  void event(const EventRecord& e) {
    if (!pending_) return;
    if (!have_kind_) {
      open_.source = e.source;
      open_.switch_index = e.switch_index;
      open_.direction = e.direction;
      have_kind_ = true;
    }
    open_.terminate = open_.terminate || e.action.terminate;
  }

 private:
  std::vector<Node> nodes_;
  Node open_;
  bool pending_ = false, have_kind_ = false, steps_ = true;
};

// Two observers as one (e.g. a result recorder and a Trace).
template <class A, class B>
struct ObserverPair {
  A& a;
  B& b;
  template <class X, class M>
  void sample(double t, const X& x, const M& m, SampleKind k) {
    a.sample(t, x, m, k);
    b.sample(t, x, m, k);
  }
  void event(const EventRecord& e) {
    a.event(e);
    b.event(e);
  }
  template <class X, class M>
  void step(double t, const X& x, const M& m, double h, double h_max, StepLimit limit) {
    if constexpr (requires { a.step(t, x, m, h, h_max, limit); }) a.step(t, x, m, h, h_max, limit);
    if constexpr (requires { b.step(t, x, m, h, h_max, limit); }) b.step(t, x, m, h, h_max, limit);
  }
};

template <int P, int N>
using DualState = std::array<Dual<P>, N>;

// One explicit RK step of tableau T (propagated weights b) in dual arithmetic: x ← x + h Σ b_i k_i,
// k_i = f(t + c_i h, x + h Σ_j a_ij k_j); t and h may carry derivatives. The sums Σ a_ij k_j
// are formed with the (double) coefficients first, then multiplied by h once per stage: a dual ×
// dual product per stage and component instead of one per coefficient; a step whose length
// does not depend on the parameters (most of them) multiplies by a double.
template <class T, int P, int N, class Model, class Mode>
[[gnu::always_inline]] inline void rk_step_dual_body(const Model& model, const Mode& mode, const Dual<P>& t,
                                                     DualState<P, N>& x, const Dual<P>& h) {
  bool h_dual = false;
  for (int k = 0; k < P; ++k) h_dual = h_dual || h.d[k] != 0.0;
  std::array<DualState<P, N>, T::stages> k;
  DualState<P, N> y;
  auto combine = [&](const double* w, int stages, const DualState<P, N>& base, DualState<P, N>& out) {
    for (int i = 0; i < N; ++i) {
      Dual<P> acc(0.0);
      for (int j = 0; j < stages; ++j)
        if (w[j] != 0.0) acc.add_scaled(w[j], k[j][i]);
      if (h_dual) acc *= h;
      else acc *= h.v;
      acc += base[i];  // base + acc (commutative: the same bits), formed in place: copying base
      out[i] = acc;    // into out first stalled on store forwarding
    }
  };
  for (int s = 0; s < T::stages; ++s) {
    if (s == 0) y = x;
    else combine(T::a[s], s, x, y);
    model.rhs(t + h * T::c[s], y.data(), k[s].data(), mode);
  }
  combine(T::b, T::stages, x, x);
}

// The step with every model call inlined, once per instruction set (core/vector_isa.hpp): a
// Dual<8>'s directions fill one AVX-512 register. The variants give the same bits.
template <class T, int P, int N, class Model, class Mode>
[[gnu::flatten]] void rk_step_dual_baseline(const Model& model, const Mode& mode, const Dual<P>& t, DualState<P, N>& x,
                                            const Dual<P>& h) {
  rk_step_dual_body<T, P, N>(model, mode, t, x, h);
}
#if TRAJOPT_HAVE_ISA_VARIANTS
template <class T, int P, int N, class Model, class Mode>
[[gnu::flatten]] TRAJOPT_TARGET_AVX2 void rk_step_dual_avx2(const Model& model, const Mode& mode, const Dual<P>& t,
                                                            DualState<P, N>& x, const Dual<P>& h) {
  rk_step_dual_body<T, P, N>(model, mode, t, x, h);
}
template <class T, int P, int N, class Model, class Mode>
[[gnu::flatten]] TRAJOPT_TARGET_AVX512 void rk_step_dual_avx512(const Model& model, const Mode& mode, const Dual<P>& t,
                                                                DualState<P, N>& x, const Dual<P>& h) {
  rk_step_dual_body<T, P, N>(model, mode, t, x, h);
}
#endif

template <class T, int P, int N, class Model, class Mode>
void rk_step_dual(VectorIsa isa, const Model& model, const Mode& mode, const Dual<P>& t, DualState<P, N>& x,
                  const Dual<P>& h) {
#if TRAJOPT_HAVE_ISA_VARIANTS
  if (isa == VectorIsa::avx512) return rk_step_dual_avx512<T, P, N>(model, mode, t, x, h);
  if (isa == VectorIsa::avx2) return rk_step_dual_avx2<T, P, N>(model, mode, t, x, h);
#else
  (void)isa;
#endif
  rk_step_dual_baseline<T, P, N>(model, mode, t, x, h);
}

template <int P, int N>
struct ReplayResult {
  bool ok = false;
  std::string message;
  DualState<P, N> before{}, after{};  // the state just before / after the last event
  Dual<P> t_event{};                  // the last event's instant
  DualState<P, N> final_state{};      // at the end of the replay
  bool ended_on_event = false;
  std::vector<DualState<P, N>> event_before;  // per event node, in order: the state before it
};

// The Model of a replay (the system's physics with the parameters as duals):
//   template <class S> void rhs(const S& t, const S* x, S* dx, const Mode& m) const;   S = Dual<P>, double
//   template <class S> void switching(const S& t, const S* x, const Mode& m, S* g) const;  S = Dual<P>, Dual<1>
//   Dual<P> time_event_time(const Node& e) const;         the instant of time event e
//   void time_event_jump(const Node& e, Dual<P>* x) const;  adds the jump's derivative (values: the record)
//   void state_event_jump(const Node& e, Dual<P>* x) const;
// x0, t0: the initial state and time with their derivatives.
template <class T, int P, ode::HybridSystem Sys, class Model>
ReplayResult<P, Sys::N> replay(const Model& model, const std::vector<typename Trace<Sys>::Node>& nodes,
                               DualState<P, Sys::N> x0, Dual<P> t0) {
  constexpr int N = Sys::N;
  using D = Dual<P>;
  ReplayResult<P, N> res;
  DualState<P, N> x = x0;
  D t = t0;
  const VectorIsa isa = vector_isa();
  auto set_values = [&](const auto& xv) {
    for (int i = 0; i < N; ++i) x[i].v = xv[i];
  };
  for (std::size_t q = 0; q < nodes.size(); ++q) {
    const auto& n = nodes[q];
    if (!n.event) {
      set_values(n.x);
      t.v = n.t;
      D end(n.t + n.h);
      if (q + 1 < nodes.size()) {
        const auto& next = nodes[q + 1];
        end = next.event && next.source == EventSource::time_event ? model.time_event_time(next) : D(next.t);
        end.v = next.t;
      }
      rk_step_dual<T, P, N>(isa, model, n.mode, t, x, end - t);
      t = end;
      continue;
    }
    set_values(n.x);
    t.v = n.t;
    if (n.source == EventSource::state_event) {
      // x is the state at the fixed instant n.t; move the instant with the root.
      std::array<double, N> xv{}, f{};
      for (int i = 0; i < N; ++i) xv[i] = n.x[i];
      model.rhs(n.t, xv.data(), f.data(), n.mode);
      std::array<D, Sys::max_switches> g{};
      model.switching(t, x.data(), n.mode, g.data());
      std::array<Dual<1>, N> xd{};
      for (int i = 0; i < N; ++i) {
        xd[i] = Dual<1>(xv[i]);
        xd[i].d[0] = f[i];
      }
      std::array<Dual<1>, Sys::max_switches> gd{};
      model.switching(Dual<1>::variable(n.t, 0), xd.data(), n.mode, gd.data());
      const int sw = n.switch_index;
      if (sw < 0 || sw >= Sys::max_switches) {
        res.message = "state event without a switch index";
        return res;
      }
      const double gdot = gd[static_cast<std::size_t>(sw)].d[0];
      if (!(std::isfinite(gdot) && gdot != 0.0)) {
        res.message = "state event tangent to its surface (dg/dt = 0): no derivative";
        return res;
      }
      // g along the trajectory near the root: g(t + s) ≈ g + ġ s, so the root moves by
      // s = −dg/ġ from t (t and x may both carry derivatives: dg is the total one).
      for (int k = 0; k < P; ++k) {
        const double s = -g[static_cast<std::size_t>(sw)].d[k] / gdot;
        t.d[k] += s;
        for (int i = 0; i < N; ++i) x[i].d[k] += f[i] * s;
      }
      res.before = x;
      model.state_event_jump(n, x.data());
    } else {
      t = model.time_event_time(n);
      t.v = n.t;
      res.before = x;
      model.time_event_jump(n, x.data());
    }
    res.event_before.push_back(res.before);
    set_values(n.x_after);
    res.after = x;
    res.t_event = t;
    res.ended_on_event = true;
    if (n.terminate) break;
  }
  res.final_state = x;
  for (const auto& xi : x) {
    bool finite = std::isfinite(xi.v);
    for (double dk : xi.d) finite = finite && std::isfinite(dk);
    if (!finite) {
      res.message = "sensitivities not finite";
      return res;
    }
  }
  res.ok = true;
  return res;
}

}  // namespace trajopt::integrators
