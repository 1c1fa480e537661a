// Parallel element groups (strap-on boosters): the mass bookkeeping of Betts' Delta III (six
// boosters at lift-off, three more at their burnout, each group jettisoned at its burnout)
// against hand-computed masses, and a vacuum multi-element burn against the rocket equation.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "core/constants.hpp"
#include "mission/ascent_evaluation.hpp"
#include "mission/ascent_from_scenario.hpp"
#include "mission/propagation_run.hpp"
#include "mission/systems.hpp"
#include "models/vehicle.hpp"
#include "ode/ascent.hpp"
#include "scenario/emit.hpp"
#include "scenario/load.hpp"
#include "scenario/scenario_test_util.hpp"

namespace trajopt {
namespace {

constexpr double g0 = constants::g0;

// Delta III of Betts (2010) Example 6.15, explicit mode, vertical flight (the masses do not
// depend on the steering). Isp = T τ / (m_p g0) so that every element runs dry at its τ.
std::string delta3_yaml(const std::string& extra_stage1 = "") {
  return R"(name: delta3_masses
kind: ascent
include: )" + std::string(TRAJOPT_SOURCE_DIR) + R"(/configs/bodies/earth.yaml
atmosphere: {model: none}
launch: {latitude_deg: 28.5, longitude_deg: 0, altitude_m: 0}
vehicle:
  payload_kg: 4164
  stages:
    - name: stage1
      inert_kg: 8830
      propellant_kg: 95550
      thrust_n: 1083100
      isp_s: 301.6877640001453
)" + extra_stage1 + R"(      element_groups:
        - {name: solids_6, count: 6, thrust_n: 628500, isp_s: 283.3336350218602, propellant_kg: 17010, inert_kg: 2280}
        - {name: solids_3, count: 3, thrust_n: 628500, isp_s: 283.3336350218602, propellant_kg: 17010, inert_kg: 2280, after_group: 1}
    - name: stage2
      inert_kg: 2480
      propellant_kg: 16820
      thrust_n: 110094
      isp_s: 467.2131137105495
burns:
  - {stage: 1, start_s: 0, duration_s: 261}
  - {stage: 2, start_s: 261, duration_s: 600}
guidance:
  phases:
    - {steering: vertical}
propagation: {end_time_s: 900}
output: {times_s: [75.2, 150.4, 261, 861]}
)";
}

double mass_at(const mission::PropagationReport& rep, double t, bool after) {
  const output::TrajectoryRow* hit = nullptr;
  for (const auto& r : rep.trajectory)
    if (std::abs(r.t_s - t) < 1e-6) {
      if (!hit || after) hit = &r;
      if (!after) break;
    }
  if (!hit) ADD_FAILURE() << "no row at t=" << t;
  return hit ? hit->mass_kg : 0.0;
}

TEST(ElementGroups, DeltaIIIMassBookkeepingAtEveryJettison) {
  scenario::testing::TempDir dir;
  const scenario::Scenario s = scenario::load_scenario(dir.write("d3.yaml", delta3_yaml()));
  EXPECT_TRUE(scenario::load_scenario(dir.write("round.yaml", scenario::to_yaml(s))) == s);
  const ode::AscentConfig c = mission::ascent_config_explicit(s);
  // Lift-off mass: 4164 + 8830 + 95550 + 2480 + 16820 + 9 × 19290 = 301454 kg (Betts).
  EXPECT_NEAR(c.initial_mass_kg, 301454.0, 1e-9);
  ASSERT_EQ(c.element_groups.size(), 2u);
  EXPECT_NEAR(c.element_groups[0].start_s, 0.0, 0);
  EXPECT_NEAR(c.element_groups[0].duration_s, 75.2, 1e-9);
  EXPECT_NEAR(c.element_groups[1].start_s, 75.2, 1e-9);
  EXPECT_NEAR(c.element_groups[1].end_s(), 150.4, 1e-9);
  const ode::AscentSystem sys(c);
  const auto rep = mission::run_propagation(sys, s.integrator, 0.0, mission::to_state<ode::AscentSystem::N>(sys.initial_state()), 900.0, 100.0,
                                            true, s.output.times_s);
  ASSERT_TRUE(rep.success()) << rep.message;
  // Hand bookkeeping: stage 1 burns 95550/261 kg/s, every booster 17010/75.2 kg/s.
  const double core = 95550.0 / 261.0, solid = 17010.0 / 75.2;
  const double m_752 = 301454.0 - 75.2 * (core + 6 * solid);
  EXPECT_NEAR(mass_at(rep, 75.2, false), m_752, 1e-6);
  EXPECT_NEAR(mass_at(rep, 75.2, true), m_752 - 6 * 2280.0, 1e-6);  // six empty casings dropped
  const double m_1504 = m_752 - 6 * 2280.0 - 75.2 * (core + 3 * solid);
  EXPECT_NEAR(mass_at(rep, 150.4, false), m_1504, 1e-6);
  EXPECT_NEAR(mass_at(rep, 150.4, true), m_1504 - 3 * 2280.0, 1e-6);
  const double m_261 = m_1504 - 3 * 2280.0 - (261.0 - 150.4) * core;
  EXPECT_NEAR(mass_at(rep, 261.0, false), m_261, 1e-6);
  EXPECT_NEAR(m_261, 4164.0 + 8830 + 2480 + 16820, 1e-6);  // stage 1 is empty now
  EXPECT_NEAR(mass_at(rep, 261.0, true), 4164.0 + 2480 + 16820, 1e-6);  // stage-1 dry mass dropped
  const double m_861 = 4164.0 + 2480 + 16820 - 600.0 * 110094.0 / (g0 * 467.2131137105495);
  EXPECT_NEAR(mass_at(rep, 861.0, true), m_861, 1e-6);
  int jettisons = 0;
  for (const auto& e : rep.events) jettisons += e.event.find("jettison") != std::string::npos;
  EXPECT_EQ(jettisons, 2);
}

TEST(ElementGroups, BurnTimeLongerThanThePropellantIsAnError) {
  scenario::testing::TempDir dir;
  std::string y = delta3_yaml();
  y.replace(y.find("inert_kg: 2280}"), 15, "inert_kg: 2280, burn_time_s: 80}");
  try {
    (void)scenario::load_scenario(dir.write("bad.yaml", y));
    ADD_FAILURE() << "no error";
  } catch (const scenario::ScenarioError& e) {
    EXPECT_EQ(e.key(), "vehicle.stages.1.element_groups.1.burn_time_s") << e.what();
    EXPECT_EQ(e.line(), 15) << e.what();
    EXPECT_NE(e.message().find("runs dry after 75.2 s"), std::string::npos) << e.what();
  }
}

TEST(ElementGroups, ShortBurnJettisonsTheUnburnedPropellantWithTheCasings) {
  models::ElementGroup g;
  g.count = 4;
  g.element.thrust_n = 1000;
  g.element.isp_s = 250;
  g.element.inert_mass_kg = 10;
  g.propellant_kg = 100;
  g.duration_s = 30;
  const double used = 1000.0 / (g0 * 250) * 30;
  EXPECT_NEAR(models::jettison_mass_kg(g), 4 * (10 + 100 - used), 1e-12);
  EXPECT_NEAR(models::time_to_dry_s(g.element, 100), 100 * g0 * 250 / 1000.0, 1e-9);
  // A thrust table: 1000 → 0 N over 100 s (Isp 250): dry when ∫T = 100 g0 250 N s.
  g.element.table = {{0, 100}, {1000, 0}, {}};
  EXPECT_TRUE(std::isinf(models::time_to_dry_s(g.element, 100)));  // needs 245 166 N s, the table gives 50 000
  // 10 kg: τ − τ²/200 = 10 g0 250 / 1000 → τ = 100 (1 − sqrt(1 − 2 · 10 g0 250 / (1000 · 100))).
  EXPECT_NEAR(models::time_to_dry_s(g.element, 10), 100.0 * (1 - std::sqrt(1 - 2 * 10 * g0 * 250 / (1000.0 * 100))),
              1e-9);
}

TEST(ElementGroups, VacuumMultiElementBurnFollowsTheRocketEquation) {
  // Almost no gravity (μ = 1 m³/s² at 1000 km), no rotation, no atmosphere: a vertical burn of
  // a core (20 kN, 300 s) with two groups of different Isp (2 × 5 kN at 250 s for 40 s; then
  // 3 × 2 kN at 200 s for 25 s, dropped after) gains exactly Σ g0 Isp_eff ln(m_start/m_end)
  // over the intervals of constant composition (Isp_eff = ΣT / Σ(T/Isp)).
  ode::AscentConfig c;
  c.body.gravity.mu = 1.0;
  c.body.gravity.reference_radius_m = 1e6;
  c.body.reference_radius_m = 1e6;
  c.body.rotation_rate_radps = 0;
  c.atmosphere.kind = models::AtmosphereKind::none;
  c.drag_enabled = false;
  models::Stage core;
  core.name = "core";
  core.thrust_n = 20e3;
  core.isp_s = 300;
  c.stages = {core};
  c.burns = {{0, 0.0, 100.0, 1.0}};
  models::ElementGroup a, b;
  a.name = "a";
  a.count = 2;
  a.element.thrust_n = 5e3;
  a.element.isp_s = 250;
  a.element.inert_mass_kg = 20;
  a.propellant_kg = 5e3 / (g0 * 250) * 40;  // dry at 40 s
  a.duration_s = 40;
  b.name = "b";
  b.count = 3;
  b.element.thrust_n = 2e3;
  b.element.isp_s = 200;
  b.element.inert_mass_kg = 5;
  b.propellant_kg = 200;
  b.start_s = 40;
  b.duration_s = 25;  // not dry: the rest is jettisoned with the casings
  c.element_groups = {a, b};
  c.phases.push_back({"up", 0.0, models::SteeringLaw::vertical, models::AngleProgram::constant(90),
                      models::AngleProgram::constant(0), std::nullopt});
  c.initial_mass_kg = 3000;
  c.launch = {0, 0, 0};
  c.end.end_time_s = 120;
  const ode::AscentSystem sys(c);
  scenario::Integrator in;
  in.rtol = 1e-12;
  const auto rep = mission::run_propagation(sys, in, 0.0, mission::to_state<ode::AscentSystem::N>(sys.initial_state()), 120.0, 0.0, false);
  ASSERT_TRUE(rep.success()) << rep.message;
  auto flow = [](double T, double isp) { return T / (g0 * isp); };
  double m = 3000, dv = 0;
  auto burn = [&](double T, double F, double L) {  // total thrust, total flow, duration
    const double m1 = m - F * L;
    dv += (T / F) * std::log(m / m1);  // T/F = g0 Isp_eff
    m = m1;
  };
  burn(20e3 + 2 * 5e3, flow(20e3, 300) + 2 * flow(5e3, 250), 40);
  m -= 2 * 20;  // group a: empty casings
  burn(20e3 + 3 * 2e3, flow(20e3, 300) + 3 * flow(2e3, 200), 25);
  m -= 3 * (5 + 200 - flow(2e3, 200) * 25);  // group b: casings and what is left
  burn(20e3, flow(20e3, 300), 35);
  const auto& x = rep.final_x;
  const double v = std::sqrt(x[3] * x[3] + x[4] * x[4] + x[5] * x[5]);
  EXPECT_NEAR(x[6], m, 1e-8);
  EXPECT_NEAR(v, dv, 1e-6 * dv) << "gravity μ/r² ~ 1e-12 m/s² changes v by < 1e-9 m/s";
}

const std::string baseline = std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/mav_baseline.yaml";

TEST(ElementGroups, ShippedDeltaIIIScenarioReproducesBettsMasses) {
  const scenario::Scenario s = scenario::load_scenario(std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/earth/delta3_betts.yaml");
  const ode::AscentSystem sys(mission::ascent_config_explicit(s));
  EXPECT_NEAR(sys.config().initial_mass_kg, 301454.0, 1e-9);  // Betts' lift-off mass
  const auto rep = mission::run_propagation(sys, s.integrator, 0.0, mission::to_state<ode::AscentSystem::N>(sys.initial_state()),
                                            s.propagation.end_time_s, 0.0, false);
  ASSERT_TRUE(rep.success()) << rep.message;
  // Cut off at the published optimum's t_f = 924.14 s: the published m(t_f) = 7529.71 kg (to
  // the 0.01 s of t_f: stage 2 burns 24.03 kg/s).
  EXPECT_NEAR(rep.final_x[6], 7529.71, 0.25);
}

// The staging mass drop at t_1 of a parameter-mode evaluation (rows just before and after).
double staging_drop(const mission::AscentEvaluation& ev, double t1) {
  return mass_at(ev.propagation, t1, false) - mass_at(ev.propagation, t1, true);
}

TEST(ElementGroups, ParameterModeLiftOffMassCarriesTheBoostersAndTheyAreDroppedAtBurnout) {
  const scenario::Scenario base = scenario::load_scenario(baseline);
  // Two strap-ons on stage 1 (1 kN, Isp 250 s, 2 kg propellant, 1 kg casing each): dry after
  // 2·g0·250/1000 = 4.9 s, jettisoned then.
  const scenario::Scenario s = scenario::load_scenario(
      baseline, {"vehicle.stages.1.element_groups=[{count: 2, thrust_n: 1000, isp_s: 250, propellant_kg: 2, inert_kg: 1}]"});
  const auto p = mission::nominal_parameters(s);
  const auto e0 = mission::evaluate_ascent(base, p, 0.3, false);
  const auto e1 = mission::evaluate_ascent(s, p, 0.3, true);
  ASSERT_TRUE(e1.propagated) << e1.failure;
  EXPECT_NEAR(e1.glom_kg - e0.glom_kg, 2 * (2.0 + 1.0), 1e-12);  // same core propellant
  const double t_dry = 2 * g0 * 250 / 1000.0;
  EXPECT_NEAR(mass_at(e1.propagation, t_dry, false) - mass_at(e1.propagation, t_dry, true), 2 * 1.0, 1e-9);
  EXPECT_NEAR(mass_at(e1.propagation, t_dry, true), e1.glom_kg - 2 * 3.0 - t_dry * 5300 / (g0 * 328.6), 1e-9);
}

TEST(ElementGroups, InertMassGrowsWithTheLoadedPropellant) {
  // Stage 1: inert 25 + 0.1 × propellant; stage 2: 20 + 0.2 × (propellant + reserve).
  const scenario::Scenario s = scenario::load_scenario(
      baseline, {"vehicle.stages.1.inert_per_propellant=0.1", "vehicle.stages.2.inert_per_propellant=0.2"});
  const auto p = mission::nominal_parameters(s);
  const double reserve = 0.3;
  const auto ev = mission::evaluate_ascent(s, p, reserve, true);
  ASSERT_TRUE(ev.propagated) << ev.failure;
  const double t1 = p[5];  // seed order: t_1
  const double prop1 = t1 * 5300 / (g0 * 328.6), prop2 = p[7] * 2700 / (g0 * 328.6);
  EXPECT_NEAR(ev.stage_propellant_kg[0], prop1, 1e-9);
  const double inert1 = 25 + 0.1 * prop1, inert2 = 20 + 0.2 * (prop2 + reserve);
  EXPECT_NEAR(ev.glom_kg, 5.0 + inert1 + prop1 + inert2 + prop2 + reserve, 1e-9);
  EXPECT_NEAR(staging_drop(ev, t1), inert1, 1e-9);
}

}  // namespace
}  // namespace trajopt
