#pragma once
// Verification system "kepler" (docs/model.md §10.2): unperturbed two-body motion, optional J2, state
// (r, v) in frame I. Analytic reference: core/elements.hpp (Kepler's equation).
#include <array>
#include <cmath>
#include <limits>

#include "core/elements.hpp"
#include "models/gravity.hpp"
#include "ode/hybrid_system.hpp"
#include "ode/single_mode.hpp"

namespace trajopt::ode {

struct TwoBodyConfig {
  models::GravityModel gravity;
  elements::KeplerElements initial_elements{3909.5e3, 0.015347, 45.0 * constants::deg, 0.0, 0.0, 0.0};
  double end_time_s = std::numeric_limits<double>::infinity();
};

class TwoBodySystem : public SingleModeSystem {
 public:
  static constexpr int N = 6;
  static constexpr std::array<StateKind, N> state_kinds{StateKind::position, StateKind::position, StateKind::position,
                                                        StateKind::velocity, StateKind::velocity, StateKind::velocity};
  using Mode = SingleModeSystem::Mode;

  explicit TwoBodySystem(TwoBodyConfig c = {}) : SingleModeSystem(c.end_time_s), cfg_(c) {}
  const TwoBodyConfig& config() const { return cfg_; }
  std::array<double, N> initial_state() const {
    const auto s = elements::cartesian_from_kepler(cfg_.initial_elements, cfg_.gravity.mu);
    return {s.r.x, s.r.y, s.r.z, s.v.x, s.v.y, s.v.z};
  }
  double period_s() const {
    const double a = cfg_.initial_elements.semi_major_axis_m;
    return constants::two_pi * std::sqrt(a * a * a / cfg_.gravity.mu);
  }
  // Analytic Kepler solution at time t (unperturbed only).
  elements::CartesianState analytic_state(double t) const {
    auto el = cfg_.initial_elements;
    const double e = el.eccentricity, a = el.semi_major_axis_m;
    const double M0 = elements::mean_from_eccentric_anomaly(elements::eccentric_from_true_anomaly(el.true_anomaly_rad, e), e);
    const double M = M0 + std::sqrt(cfg_.gravity.mu / (a * a * a)) * t;
    el.true_anomaly_rad = elements::true_from_eccentric_anomaly(elements::solve_kepler(M, e), e);
    return elements::cartesian_from_kepler(el, cfg_.gravity.mu);
  }

  template <class S>
  void rhs(const S& /*t*/, const S* x, S* dxdt, const Mode&) const {
    const Vec3<S> a = models::gravity_acceleration(Vec3<S>{x[0], x[1], x[2]}, cfg_.gravity);
    dxdt[0] = x[3];
    dxdt[1] = x[4];
    dxdt[2] = x[5];
    dxdt[3] = a.x;
    dxdt[4] = a.y;
    dxdt[5] = a.z;
  }

 private:
  TwoBodyConfig cfg_;
};

static_assert(HybridSystem<TwoBodySystem>);

}  // namespace trajopt::ode
