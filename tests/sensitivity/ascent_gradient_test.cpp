// Exact derivatives of the baseline ascent problem (mission/ascent_sensitivity.hpp) against
// central differences of its own evaluations at a tight integrator tolerance: the objective and
// every constraint with respect to every variable, at points whose propagations have every event
// kind (time events with parameter-dependent instants, staging, atmosphere-section and Mach
// state events, the apoapsis and its insertion burn).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "core/vector_isa.hpp"
#include "mission/ascent_problem.hpp"
#include "mission/ascent_sensitivity.hpp"
#include "optimise/gradients.hpp"
#include "scenario/load.hpp"

namespace {

using trajopt::mission::AscentProblem;
namespace sc = trajopt::scenario;
namespace opt = trajopt::optimise;
namespace integ = trajopt::integrators;

const std::string baseline = std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/mav_baseline.yaml";

// rtol 1e-13: the propagation's noise (step sequence changing with the parameters) then sits
// far below the central differences' truncation error at the steps below.
sc::Scenario tight(std::vector<std::string> sets = {}) {
  sets.insert(sets.end(), {"integrator.tolerance=1e-13", "integrator.atol_position_m=1e-8",
                           "integrator.atol_velocity_mps=1e-11", "integrator.atol_mass_kg=1e-11",
                           "optimiser.gradients=exact"});
  return sc::load_scenario(baseline, sets);
}

std::vector<double> flatten(const opt::Evaluation& e) {
  std::vector<double> v{e.objective};
  v.insert(v.end(), e.eq.begin(), e.eq.end());
  v.insert(v.end(), e.ineq.begin(), e.ineq.end());
  return v;
}

struct Comparison {
  double worst = 0;
  std::string where;
};

// Largest |exact − central| / max(|exact|, |central|, 1e-3 × the row's largest entry, 1e-8),
// over every row (objective, eq, ineq) and variable. The central difference of each entry is
// the closest of three steps, 1e-4, 2e-5 and 4e-6 × the variable's range: the large step has
// the truncation error (h/T)² of the ascent's time scales T near events, the small one the
// propagation's noise (its step sequence changes with the parameters); no single step suits
// every variable.
Comparison compare(const AscentProblem& p, const std::vector<double>& x) {
  {
    integ::Trace<trajopt::ode::AscentSystem> trace;
    const auto params = p.parameters(x.data());
    const auto ev = trajopt::mission::evaluate_ascent_traced(p.scenario(), params, p.reserve_kg(x.data()), false, trace);
    const auto d = trajopt::mission::ascent_sensitivities(p.scenario(), params, p.reserve_kg(x.data()), p.active_parameters(), ev, trace);
    EXPECT_TRUE(d.ok) << d.reason;
  }
  opt::Gradient g;
  if (!p.gradient(x.data(), g)) {
    ADD_FAILURE() << "no gradient";
    return {1e300, "no gradient"};
  }
  const std::size_t n = p.dimension(), m = p.n_constraints();
  const auto lo = p.lower(), hi = p.upper();
  const auto names = p.variable_names();
  auto exact_at = [&](std::size_t r, std::size_t j) { return r == 0 ? g.objective[j] : g.jacobian[(r - 1) * n + j]; };
  std::vector<std::vector<double>> fd(m + 1, std::vector<double>(n));
  for (std::size_t j = 0; j < n; ++j) {
    for (const double step : {1e-4, 2e-5, 4e-6}) {
      const double h = step * (hi[j] - lo[j]);
      std::vector<double> xp = x, xm = x;
      xp[j] += h;
      xm[j] -= h;
      const auto ep = p.evaluate(xp.data()), em = p.evaluate(xm.data());
      EXPECT_TRUE(ep.ok && em.ok) << names[j];
      const auto vp = flatten(ep), vm = flatten(em);
      for (std::size_t r = 0; r <= m; ++r) {
        const double d = (vp[r] - vm[r]) / (xp[j] - xm[j]);
        if (step == 1e-4 || std::abs(d - exact_at(r, j)) < std::abs(fd[r][j] - exact_at(r, j))) fd[r][j] = d;
      }
    }
  }
  Comparison c;
  const auto cnames = p.constraint_names();
  for (std::size_t r = 0; r <= m; ++r) {
    std::vector<double> exact(n);
    for (std::size_t j = 0; j < n; ++j) exact[j] = r == 0 ? g.objective[j] : g.jacobian[(r - 1) * n + j];
    if (r > 0 && cnames[r - 1] == "insertion_radial_velocity") {
      // r̂·v at the located apoapsis is 0 up to the location's tolerance (1e-12 s): its derivative
      // is 0 and the differences see only that tolerance.
      for (std::size_t j = 0; j < n; ++j) {
        EXPECT_LT(std::abs(exact[j]), 1e-12) << names[j];
        EXPECT_LT(std::abs(fd[r][j]), 1e-8) << names[j];
      }
      continue;
    }
    double row_scale = 0;
    for (std::size_t j = 0; j < n; ++j) row_scale = std::max({row_scale, std::abs(exact[j]), std::abs(fd[r][j])});
    for (std::size_t j = 0; j < n; ++j) {
      const double e = std::abs(exact[j] - fd[r][j]) / std::max({std::abs(exact[j]), std::abs(fd[r][j]), 1e-3 * row_scale, 1e-8});
      if (e > c.worst) {
        c.worst = e;
        char buf[96];
        std::snprintf(buf, sizeof buf, ": exact %.10g, central %.10g", exact[j], fd[r][j]);
        c.where = "row " + std::to_string(r) + " (" + (r == 0 ? std::string("objective") : cnames[r - 1]) + "), variable " +
                  names[j] + buf;
      }
    }
  }
  return c;
}

// Event kinds in the propagation behind x: time events, state events, and a terminal one.
void expect_every_event_kind(const AscentProblem& p, const std::vector<double>& x) {
  integ::Trace<trajopt::ode::AscentSystem> trace;
  const auto ev = trajopt::mission::evaluate_ascent_traced(p.scenario(), p.parameters(x.data()), p.reserve_kg(x.data()), false, trace);
  ASSERT_TRUE(ev.reached_insertion) << ev.failure;
  int time_events = 0, state_events = 0, staging = 0;
  for (const auto& n : trace.nodes()) {
    if (!n.event) continue;
    (n.source == integ::EventSource::state_event ? state_events : time_events) += 1;
    staging += n.source == integ::EventSource::time_event && !n.terminate && n.x_after[6] < n.x[6] - 1.0;
  }
  EXPECT_GE(time_events, 5);  // control_1, gravity_turn, stage-1 burnout + staging, ignition, burnout
  EXPECT_GE(state_events, 6);  // atmosphere sections and Mach knots, then the apoapsis
  EXPECT_EQ(staging, 1);
  EXPECT_TRUE(trace.nodes().back().event && trace.nodes().back().terminate);
}

std::vector<double> at(const AscentProblem& p, std::vector<std::pair<std::string, double>> values) {
  auto params = p.parameters(p.nominal_point().data());
  double reserve = p.nominal_point().back();
  for (const auto& [k, v] : values) {
    if (k == "reserve") {
      reserve = v;
      continue;
    }
    params[sc::index(*sc::ascent_parameter_named(k))] = v;
  }
  return p.point(params, reserve);
}

TEST(AscentGradient, MatchesCentralDifferencesAtSeveralPoints) {
  const AscentProblem p(tight());
  ASSERT_TRUE(p.has_gradient());
  const std::vector<std::vector<double>> points{
      p.nominal_point(),
      at(p, {{"t_v", 4.0}, {"t_T1", 18.0}, {"eps_T1", 30.0}, {"psi_T1", 50.0}, {"t_1", 50.0}, {"t_c1", 450.0}, {"t_2", 35.0}, {"reserve", 3.0}}),
      at(p, {{"t_v", 6.0}, {"t_T1", 25.0}, {"eps_T1", 25.0}, {"psi_T1", 45.0}, {"t_1", 45.0}, {"t_c1", 600.0}, {"t_2", 28.0}, {"reserve", 1.0}}),
  };
  for (std::size_t i = 0; i < points.size(); ++i) {
    SCOPED_TRACE("point " + std::to_string(i));
    expect_every_event_kind(p, points[i]);
    const Comparison c = compare(p, points[i]);
    RecordProperty("max_relative_difference_point_" + std::to_string(i), std::to_string(c.worst));
    std::printf("point %zu: max relative difference %.3g at %s\n", i, c.worst, c.where.c_str());
    EXPECT_LT(c.worst, 1e-6) << c.where;
  }
}

// The rhs parameters (a phase's own thrust and angles) and the target orbit, active as well.
TEST(AscentGradient, RhsParametersAndTargetOrbitActive) {
  const AscentProblem p(tight({"ascent_parameters.T_T1.active=true", "ascent_parameters.T_T1.lower=4000",
                               "ascent_parameters.T_T1.upper=5300", "ascent_parameters.t_T2.value=5",
                               "ascent_parameters.t_T2.active=true", "ascent_parameters.t_T2.lower=0",
                               "ascent_parameters.t_T2.upper=20", "ascent_parameters.eps_T2.value=3",
                               "ascent_parameters.eps_T2.active=true", "ascent_parameters.eps_T2.lower=-10",
                               "ascent_parameters.eps_T2.upper=10", "ascent_parameters.T_T2.value=2500",
                               "ascent_parameters.T_T2.active=true", "ascent_parameters.T_T2.lower=2000",
                               "ascent_parameters.T_T2.upper=2700", "ascent_parameters.a.value=3909.5e3",
                               "ascent_parameters.a.active=true",
                               "ascent_parameters.a.lower=3900e3", "ascent_parameters.a.upper=3920e3",
                               "ascent_parameters.i.value=45", "ascent_parameters.i.active=true", "ascent_parameters.i.lower=40",
                               "ascent_parameters.i.upper=50"}));
  ASSERT_EQ(p.dimension(), 14u);
  const auto x = at(p, {{"T_T1", 5000.0}, {"t_c1", 480.0}, {"t_2", 32.0}});
  expect_every_event_kind(p, x);
  const Comparison c = compare(p, x);
  RecordProperty("max_relative_difference", std::to_string(c.worst));
  std::printf("13 parameters: max relative difference %.3g at %s\n", c.worst, c.where.c_str());
  EXPECT_LT(c.worst, 2e-6) << c.where;
}

// The dual RK step's variants for wider instruction sets (core/vector_isa.hpp) give the
// baseline's bits: every entry of the gradient, at points with every event kind and with 14
// variables (Dual<16>).
TEST(AscentGradient, EveryInstructionSetGivesTheSameBits) {
  using trajopt::VectorIsa;
  if (trajopt::detected_vector_isa() == VectorIsa::baseline) GTEST_SKIP() << "this CPU has no wider instruction set";
  const AscentProblem p(tight());
  const AscentProblem wide(tight({"ascent_parameters.T_T1.active=true", "ascent_parameters.T_T1.lower=4000",
                                  "ascent_parameters.T_T1.upper=5300", "ascent_parameters.T_T2.value=2500",
                                  "ascent_parameters.T_T2.active=true", "ascent_parameters.T_T2.lower=2000",
                                  "ascent_parameters.T_T2.upper=2700", "ascent_parameters.i.value=45",
                                  "ascent_parameters.i.active=true", "ascent_parameters.i.lower=40",
                                  "ascent_parameters.i.upper=50"}));
  ASSERT_GT(wide.dimension(), 8u);
  for (const AscentProblem* q : {&p, &wide}) {
    const auto x = q->nominal_point();
    q->evaluate(x.data());
    auto gradient = [&](VectorIsa isa) {
      EXPECT_TRUE(trajopt::force_vector_isa(isa));
      opt::Gradient g;
      EXPECT_TRUE(q->gradient(x.data(), g));
      trajopt::force_vector_isa(std::nullopt);
      std::vector<double> all = g.objective;
      all.insert(all.end(), g.jacobian.begin(), g.jacobian.end());
      return all;
    };
    const auto base = gradient(VectorIsa::baseline);
    for (VectorIsa isa : {VectorIsa::avx2, VectorIsa::avx512}) {
      if (static_cast<int>(isa) > static_cast<int>(trajopt::detected_vector_isa())) continue;
      const auto g = gradient(isa);
      ASSERT_EQ(g.size(), base.size());
      for (std::size_t i = 0; i < g.size(); ++i)
        EXPECT_EQ(g[i], base[i]) << trajopt::to_string(isa) << ", entry " << i << " of " << q->dimension() << " variables";
    }
  }
}

// TSI has no sensitivity pass: the problem says so and the solvers use finite differences.
TEST(AscentGradient, TsiDeclines) {
  const AscentProblem p(sc::load_scenario(baseline, {"integrator.method=tsi", "optimiser.gradients=exact"}));
  EXPECT_FALSE(p.has_gradient());
  EXPECT_NE(trajopt::mission::sensitivities_unavailable(p.scenario()), "");
}

}  // namespace
