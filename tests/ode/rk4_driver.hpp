#pragma once
// Test-only fixed-step RK4 propagation with exact time events and bisected state events.
// It is a sanity tool for the models; the real integrators live in lib/integrators/.
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "ode/hybrid_system.hpp"

namespace trajopt::testing {

template <class Sys>
struct Rk4Result {
  double t = 0;
  std::array<double, Sys::N> x{};
  typename Sys::Mode mode{};
  struct Event {
    double t;
    std::string name, detail;
  };
  std::vector<Event> events;
  bool terminated = false;
  int steps = 0;
};

template <class Sys>
std::array<double, Sys::N> rk4_step(const Sys& sys, const typename Sys::Mode& m, double t, const std::array<double, Sys::N>& x,
                                    double h) {
  constexpr int N = Sys::N;
  std::array<double, N> k1, k2, k3, k4, y, out;
  sys.rhs(t, x.data(), k1.data(), m);
  for (int i = 0; i < N; ++i) y[i] = x[i] + 0.5 * h * k1[i];
  sys.rhs(t + 0.5 * h, y.data(), k2.data(), m);
  for (int i = 0; i < N; ++i) y[i] = x[i] + 0.5 * h * k2[i];
  sys.rhs(t + 0.5 * h, y.data(), k3.data(), m);
  for (int i = 0; i < N; ++i) y[i] = x[i] + h * k3[i];
  sys.rhs(t + h, y.data(), k4.data(), m);
  for (int i = 0; i < N; ++i) out[i] = x[i] + h / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
  return out;
}

template <class Sys>
Rk4Result<Sys> propagate_rk4(const Sys& sys, std::array<double, Sys::N> x0, double h, double t_max, int max_steps = 10'000'000) {
  Rk4Result<Sys> res;
  res.x = x0;
  res.mode = sys.initial_mode(0.0, res.x.data());
  constexpr int M = Sys::max_switches > 0 ? Sys::max_switches : 1;
  while (res.t < t_max && res.steps < max_steps) {
    const double te_sys = sys.next_time_event(res.t, res.mode);
    const double te = std::min(te_sys, t_max);
    const double hs = std::min(h, te - res.t);
    const bool lands_on_event = hs == te - res.t;
    auto x1 = rk4_step(sys, res.mode, res.t, res.x, hs);
    ++res.steps;
    const int n = sys.num_switches(res.mode);
    std::array<double, M> g0{}, g1{};
    sys.switching(res.t, res.x.data(), res.mode, g0.data());
    sys.switching(res.t + hs, x1.data(), res.mode, g1.data());
    int hit = -1;
    double s_hit = hs;
    for (int i = 0; i < n; ++i) {
      if (g0[i] == 0.0 || (g0[i] > 0) == (g1[i] > 0)) continue;
      double lo = 0, hi = hs;  // sign(g(lo)) = sign(g0), sign(g(hi)) ≠ sign(g0)
      while (hi - lo > 1e-13 * std::max(1.0, res.t)) {
        const double mid = 0.5 * (lo + hi);
        const auto xm = rk4_step(sys, res.mode, res.t, res.x, mid);
        std::array<double, M> gm{};
        sys.switching(res.t + mid, xm.data(), res.mode, gm.data());
        ((gm[i] > 0) == (g0[i] > 0) ? lo : hi) = mid;
      }
      if (hi < s_hit || hit < 0) {
        s_hit = hi;
        hit = i;
      }
    }
    if (hit >= 0) {
      const int dir = g0[hit] < 0 ? +1 : -1;
      res.x = rk4_step(sys, res.mode, res.t, res.x, s_hit);
      res.t += s_hit;
      const ode::EventAction a = sys.on_switch(hit, dir, res.t, res.x.data(), res.mode);
      if (a.record) {
        const auto text = ode::event_text(sys, a);
        res.events.push_back({res.t, text.name, text.detail});
      }
      if (a.terminate) {
        res.terminated = true;
        return res;
      }
      continue;
    }
    res.x = x1;
    res.t = lands_on_event ? te : res.t + hs;
    if (lands_on_event && te == te_sys) {
      const ode::EventAction a = sys.on_time_event(res.t, res.x.data(), res.mode);
      if (a.record) {
        const auto text = ode::event_text(sys, a);
        res.events.push_back({res.t, text.name, text.detail});
      }
      if (a.terminate) {
        res.terminated = true;
        return res;
      }
    }
  }
  return res;
}

}  // namespace trajopt::testing
