// launch.azimuth_deg: the azimuth of the angles / linear_tangent phases that give none, checked
// against the closed form of the orbit plane, cos i = cos φ sin ψ (non-rotating body, vacuum).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "core/constants.hpp"
#include "mission/program_evaluation.hpp"
#include "mission/program_problem.hpp"
#include "scenario/load.hpp"
#include "scenario/scenario_test_util.hpp"
#include "support/bad_input.hpp"

namespace trajopt {
namespace {

const std::string src = TRAJOPT_SOURCE_DIR;
const std::string lunar = src + "/scenarios/moon/lunar_ascent.yaml";

// The lunar ascent without its phase azimuth, from latitude φ, on a non-rotating Moon, cut off
// after 30 s (about 0.5 km downrange: the rhumb-line drift of the plane is below 0.01°).
scenario::Scenario short_ascent(double lat_deg, const std::string& azimuth_key) {
  std::string text = testing::slurp(lunar);
  for (std::size_t p; (p = text.find("../../configs/")) != std::string::npos;) text.replace(p, 14, src + "/configs/");
  const std::string phase = ", azimuth_deg: 90.0}";
  const auto at = text.find(phase);
  EXPECT_NE(at, std::string::npos);
  text.replace(at, phase.size(), "}");
  scenario::testing::TempDir d;
  d.write("s.yaml", text);
  return scenario::load_scenario(d.path("s.yaml"),
                                 {"body.rotation_rate_radps=0", "launch.latitude_deg=" + std::to_string(lat_deg), azimuth_key,
                                  "burns.1.duration_s=30", "design.variables.1.lower=20", "design.variables.1.value=30"});
}

double inclination_deg(const scenario::Scenario& s) {
  const mission::ProgramProblem p(s);
  const std::vector<double> x = p.nominal_point();
  const auto ev = mission::evaluate_program(s, x.data(), false);
  EXPECT_TRUE(ev.propagated) << ev.failure;
  return ev.elements.inclination_rad / constants::deg;
}

TEST(LaunchAzimuth, FillsThePhaseAzimuthAndSetsTheOrbitPlane) {
  for (double lat : {0.0, 30.0, 50.0}) {
    for (double az : {90.0, 60.0, 135.0}) {
      const auto s = short_ascent(lat, "launch.azimuth_deg=" + std::to_string(az));
      ASSERT_EQ(s.guidance.phases[1].azimuth_deg.deg.size(), 1u);
      EXPECT_EQ(s.guidance.phases[1].azimuth_deg.deg[0], az);
      const double closed = std::acos(std::cos(lat * constants::deg) * std::sin(az * constants::deg)) / constants::deg;
      EXPECT_NEAR(inclination_deg(s), closed, 0.01) << "lat " << lat << " az " << az;
    }
  }
}

TEST(LaunchAzimuth, UnusedOrOutOfRangeIsABadInput) {
  struct Bad {
    std::string file, body, key, message;
    int line;
  };
  const std::string baseline = src + "/scenarios/mav_baseline.yaml";
  const std::vector<Bad> table{
      {lunar, "launch:\n  azimuth_deg: 400\n", "launch.azimuth_deg", "must be in [-360, 360], found 400", 3},
      // the lunar ascent's one linear_tangent phase gives its own azimuth
      {lunar, "launch:\n  azimuth_deg: 45\n", "launch.azimuth_deg",
       "no guidance phase uses it (only angles and linear_tangent phases without their own azimuth_deg do)", 3},
      {baseline, "launch:\n  azimuth_deg: 45\n", "launch.azimuth_deg",
       "used by the guidance phases of explicit mode (parameter mode steers by psi_T1, psi_T2)", 3},
  };
  for (const auto& b : table) testing::expect_check_and_run_reject(b.file, b.body, b.line, b.key, b.message);
}

}  // namespace
}  // namespace trajopt
