// The sensitivity replay (integrators/sensitivity.hpp) against closed forms: the two-body state
// transition matrix (Kepler's equation) and a vacuum constant-thrust vertical ascent whose
// burnout is a parameter-dependent time event, with a state event that changes the dynamics
// (saltation) and an apex that ends it.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "core/dual.hpp"
#include "integrators/propagate.hpp"
#include "integrators/rk/steppers.hpp"
#include "integrators/sensitivity.hpp"
#include "ode/two_body.hpp"

namespace trajopt {
namespace {

namespace integ = integrators;

// ---- vacuum vertical ascent ------------------------------------------------------------------
// State (h, v, m). Burn with thrust T until t_b (time event), then ballistic in gravity g1;
// above altitude H (state event, rising) gravity is g2; the apex v = 0 (state event) ends it.
struct VerticalMode {
  bool burning = true;
  bool high = false;
  int next_event = 0;
};

constexpr double c_ex = 3000.0;  // exhaust speed g0·Isp [m/s]
constexpr double g1 = 3.7, g2 = 2.5, H = 20000.0;

// The right-hand side, written once for the system (double thrust) and the replay (dual).
template <class S, class Q>
void vertical_rhs(const S* x, S* dx, const VerticalMode& m, const Q& thrust) {
  const double g = m.high ? g2 : g1;
  dx[0] = x[1];
  if (m.burning) {
    dx[1] = thrust / x[2] - g;
    dx[2] = -(thrust / c_ex);
  } else {
    dx[1] = S(-g);
    dx[2] = S(0.0);
  }
}

class VerticalAscent {
 public:
  static constexpr int N = 3;
  static constexpr int max_switches = 2;
  static constexpr std::array<ode::StateKind, N> state_kinds{ode::StateKind::position, ode::StateKind::velocity,
                                                             ode::StateKind::mass};
  using Mode = VerticalMode;
  VerticalAscent(double thrust, double t_b) : thrust_(thrust), t_b_(t_b) {}

  Mode initial_mode(double, const double*) const { return {}; }
  template <class S>
  void rhs(const S&, const S* x, S* dx, const Mode& m) const {
    vertical_rhs(x, dx, m, thrust_);
  }
  int num_switches(const Mode& m) const { return m.burning ? 0 : (m.high ? 1 : 2); }
  // burning: none; ballistic below H: (h − H), apex v; above H: apex v.
  template <class S>
  void switching(const S&, const S* x, const Mode& m, S* g) const {
    if (m.burning) return;
    if (m.high) {
      g[0] = x[1];
    } else {
      g[0] = (x[0] - H) * 1e-3;
      g[1] = x[1];
    }
  }
  double next_time_event(double, const Mode& m) const { return m.next_event == 0 ? t_b_ : ode::never; }
  ode::EventAction on_time_event(double, double*, Mode& m) const {
    m.burning = false;
    m.next_event = 1;
    return {false, true, "burnout", ""};
  }
  ode::EventAction on_switch(int i, int direction, double, double*, Mode& m) const {
    if (!m.high && i == 0 && direction > 0) {
      m.high = true;
      return {false, true, "high", ""};
    }
    if ((m.high && i == 0) || (!m.high && i == 1)) return {true, true, "apex", ""};
    return {false, false, "", ""};
  }

 private:
  double thrust_, t_b_;
};
static_assert(ode::HybridSystem<VerticalAscent>);

// Directions: 0 thrust, 1 burn time, 2 lift-off mass.
template <int P>
struct VerticalReplay {
  Dual<P> thrust, t_b;
  template <class S>
  void rhs(const S&, const S* x, S* dx, const VerticalMode& m) const {
    if constexpr (std::is_same_v<S, Dual<P>>) vertical_rhs(x, dx, m, thrust);
    else vertical_rhs(x, dx, m, thrust.v);
  }
  template <class S>
  void switching(const S& t, const S* x, const VerticalMode& m, S* g) const {
    VerticalAscent(thrust.v, t_b.v).switching(t, x, m, g);
  }
  Dual<P> time_event_time(const integ::Trace<VerticalAscent>::Node&) const { return t_b; }
  void time_event_jump(const integ::Trace<VerticalAscent>::Node&, Dual<P>*) const {}
  void state_event_jump(const integ::Trace<VerticalAscent>::Node&, Dual<P>*) const {}
};

// The closed form: apex time, altitude and mass, in any scalar (duals give its derivatives).
template <class S>
std::array<S, 3> vertical_apex(const S& thrust, const S& t_b, const S& m0) {
  const S q = thrust / c_ex;
  const S mb = m0 - q * t_b;
  const S vb = c_ex * log(m0 / mb) - g1 * t_b;
  // h(t) = c[t ln m0 + (m ln m − m − m0 ln m0 + m0)/q] − g t²/2 with m = m0 − q t
  const S hb = c_ex * (t_b * log(m0) + (mb * log(mb) - mb - m0 * log(m0) + m0) / q) - 0.5 * g1 * t_b * t_b;
  // ballistic in g1 up to H: hb + vb s − g1 s²/2 = H, the first root
  const S s = (vb - sqrt(vb * vb - 2.0 * g1 * (H - hb))) / g1;
  const S vH = vb - g1 * s;
  return {t_b + s + vH / g2, H + vH * vH / (2.0 * g2), mb};
}

TEST(SensitivityReplay, VacuumAscentAgainstClosedForm) {
  const double thrust = 6000.0, t_b = 40.0, m0 = 300.0;
  const VerticalAscent sys(thrust, t_b);
  integ::ToleranceSettings tol;
  tol.rtol = 1e-13;
  tol.atol_position_m = 1e-9;
  tol.atol_velocity_mps = 1e-12;
  tol.atol_mass_kg = 1e-12;
  integ::rk::RKF78Stepper<VerticalAscent> stepper(tol);
  integ::Trace<VerticalAscent> trace;
  integ::PropagateOptions opt;
  const Eigen::Vector3d x0(0.0, 0.0, m0);
  const auto res = integ::propagate(sys, stepper, 0.0, x0, opt, trace);
  ASSERT_EQ(res.status, integ::PropagationStatus::terminated);

  using D = Dual<3>;
  const VerticalReplay<3> model{D::variable(thrust, 0), D::variable(t_b, 1)};
  integ::DualState<3, 3> xd{D(0.0), D(0.0), D::variable(m0, 2)};
  const auto r = integ::replay<integ::rk::RKF78, 3, VerticalAscent>(model, trace.nodes(), xd, D(0.0));
  ASSERT_TRUE(r.ok) << r.message;
  ASSERT_TRUE(r.ended_on_event);
  // three events: burnout (time), H (state, changes gravity), apex (state, terminal)
  int events = 0, state_events = 0;
  for (const auto& n : trace.nodes()) {
    events += n.event;
    state_events += n.event && n.source == integ::EventSource::state_event;
  }
  EXPECT_EQ(events, 3);
  EXPECT_EQ(state_events, 2);

  const auto apex = vertical_apex(D::variable(thrust, 0), D::variable(t_b, 1), D::variable(m0, 2));
  EXPECT_NEAR(r.t_event.v, apex[0].v, 1e-9 * apex[0].v);
  EXPECT_NEAR(r.before[0].v, apex[1].v, 1e-9 * apex[1].v);
  for (int k = 0; k < 3; ++k) {
    SCOPED_TRACE(k);
    auto near = [](double a, double b) { EXPECT_NEAR(a, b, 1e-8 * std::max(1.0, std::abs(b))) << a << " vs " << b; };
    near(r.t_event.d[k], apex[0].d[k]);
    near(r.before[0].d[k], apex[1].d[k]);
    near(r.before[1].d[k], 0.0);  // v = 0 at every apex
    near(r.before[2].d[k], apex[2].d[k]);
  }
}

// ---- two-body STM ------------------------------------------------------------------------------
struct KeplerReplay {
  using D = Dual<6>;
  using Node = integ::Trace<ode::TwoBodySystem>::Node;
  const ode::TwoBodySystem& sys;
  template <class S>
  void rhs(const S& t, const S* x, S* dx, const ode::TwoBodySystem::Mode& m) const {
    sys.rhs(t, x, dx, m);
  }
  template <class S>
  void switching(const S&, const S*, const ode::TwoBodySystem::Mode&, S*) const {}
  D time_event_time(const Node& e) const { return D(e.t); }
  void time_event_jump(const Node&, D*) const {}
  void state_event_jump(const Node&, D*) const {}
};

// The final state's derivatives along six initial-state directions (those of the six orbital
// elements) against the same derivatives of the analytic Kepler solution.
TEST(SensitivityReplay, KeplerStateTransitionAgainstKeplersEquation) {
  ode::TwoBodyConfig cfg;
  cfg.gravity.mu = 4.282837e13;
  cfg.initial_elements = {3909.5e3, 0.1, 45.0 * constants::deg, 0.3, 0.7, 0.2};
  const double t_end = 0.7 * ode::TwoBodySystem(cfg).period_s();
  cfg.end_time_s = t_end;
  const ode::TwoBodySystem sys(cfg);

  integ::ToleranceSettings tol;
  tol.rtol = 1e-13;
  tol.atol_position_m = 1e-7;
  tol.atol_velocity_mps = 1e-10;
  integ::rk::RKF78Stepper<ode::TwoBodySystem> stepper(tol);
  integ::Trace<ode::TwoBodySystem> trace;
  integ::PropagateOptions opt;
  const auto xi = sys.initial_state();
  Eigen::Matrix<double, 6, 1> x0;
  for (int i = 0; i < 6; ++i) x0[i] = xi[static_cast<std::size_t>(i)];
  const auto res = integ::propagate(sys, stepper, 0.0, x0, opt, trace);
  ASSERT_TRUE(res.success()) << res.message;

  // element k perturbed by ±h: initial and analytic final states
  auto element = [](elements::KeplerElements& el, int k) -> double& {
    switch (k) {
      case 0: return el.semi_major_axis_m;
      case 1: return el.eccentricity;
      case 2: return el.inclination_rad;
      case 3: return el.raan_rad;
      case 4: return el.argument_of_periapsis_rad;
      default: return el.true_anomaly_rad;
    }
  };
  auto flat = [](const elements::CartesianState& s) {
    return std::array<double, 6>{s.r.x, s.r.y, s.r.z, s.v.x, s.v.y, s.v.z};
  };
  using D = Dual<6>;
  integ::DualState<6, 6> xd{};
  std::array<std::array<double, 6>, 6> expected{};  // [k][i] = ∂x_i(t_end)/∂el_k
  for (int i = 0; i < 6; ++i) xd[i] = D(x0[i]);
  for (int k = 0; k < 6; ++k) {
    const double h = k == 0 ? 1.0 : 1e-6;
    ode::TwoBodyConfig up = cfg, down = cfg;
    element(up.initial_elements, k) += h;
    element(down.initial_elements, k) -= h;
    const auto a0 = flat(elements::cartesian_from_kepler(up.initial_elements, cfg.gravity.mu));
    const auto b0 = flat(elements::cartesian_from_kepler(down.initial_elements, cfg.gravity.mu));
    const auto a1 = flat(ode::TwoBodySystem(up).analytic_state(t_end));
    const auto b1 = flat(ode::TwoBodySystem(down).analytic_state(t_end));
    for (int i = 0; i < 6; ++i) {
      xd[i].d[k] = (a0[i] - b0[i]) / (2.0 * h);
      expected[k][i] = (a1[i] - b1[i]) / (2.0 * h);
    }
  }
  const KeplerReplay model{sys};
  const auto r = integ::replay<integ::rk::RKF78, 6, ode::TwoBodySystem>(model, trace.nodes(), xd, D(0.0));
  ASSERT_TRUE(r.ok) << r.message;
  for (int k = 0; k < 6; ++k) {
    double scale_r = 0, scale_v = 0;
    for (int i = 0; i < 3; ++i) {
      scale_r = std::max(scale_r, std::abs(expected[k][i]));
      scale_v = std::max(scale_v, std::abs(expected[k][i + 3]));
    }
    for (int i = 0; i < 6; ++i) {
      SCOPED_TRACE(::testing::Message() << "element " << k << " component " << i);
      // the closed form's own central difference is good to ~1e-8 of its scale
      EXPECT_NEAR(r.final_state[i].d[k], expected[k][i], 2e-7 * (i < 3 ? scale_r : scale_v));
    }
  }
}

}  // namespace
}  // namespace trajopt
