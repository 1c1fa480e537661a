// `trajopt run` on the shipped program-mode scenarios, judged by independent arithmetic on the
// written files: the orbital elements of final_state.csv by textbook formulas (not
// core/elements.hpp), the mass against the rocket equation, Betts' published optimum.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "scenario/scenario_test_util.hpp"
#include "support/slurp.hpp"

namespace {

using trajopt::scenario::testing::CliRun;
using trajopt::scenario::testing::run_in;
using trajopt::scenario::testing::TempDir;

const std::string src = TRAJOPT_SOURCE_DIR;
constexpr double pi = 3.14159265358979323846, g0 = 9.80665;

std::map<std::string, std::string> key_values(const std::filesystem::path& csv) {
  std::map<std::string, std::string> kv;
  std::istringstream in(trajopt::testing::slurp(csv));
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto c = line.find(',');
    if (c != std::string::npos) kv[line.substr(0, c)] = line.substr(c + 1);
  }
  return kv;
}

// The one data row of final_state.csv by column name.
std::map<std::string, double> final_state(const std::filesystem::path& csv) {
  std::istringstream in(trajopt::testing::slurp(csv));
  std::string head, row, cell;
  std::getline(in, head);
  std::getline(in, row);
  std::vector<std::string> names;
  for (std::istringstream h(head); std::getline(h, cell, ',');) names.push_back(cell);
  std::map<std::string, double> out;
  std::istringstream r(row);
  for (const auto& n : names) {
    std::getline(r, cell, ',');
    out[n] = std::strtod(cell.c_str(), nullptr);
  }
  return out;
}

struct Elements {
  double a, e, i_deg, raan_deg, argp_deg;
};

// Vallado, Fundamentals of Astrodynamics, Algorithm 9 (RV2COE), angles in [0, 360).
Elements elements_of(const std::map<std::string, double>& f, double mu) {
  const double r[3] = {f.at("x_m"), f.at("y_m"), f.at("z_m")}, v[3] = {f.at("vx_mps"), f.at("vy_mps"), f.at("vz_mps")};
  const double rn = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
  const double v2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
  const double h[3] = {r[1] * v[2] - r[2] * v[1], r[2] * v[0] - r[0] * v[2], r[0] * v[1] - r[1] * v[0]};
  const double hn = std::sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
  const double n[3] = {-h[1], h[0], 0.0};
  const double nn = std::hypot(n[0], n[1]);
  const double rv = r[0] * v[0] + r[1] * v[1] + r[2] * v[2];
  double ev[3];
  for (int k = 0; k < 3; ++k) ev[k] = ((v2 - mu / rn) * r[k] - rv * v[k]) / mu;
  const double e = std::sqrt(ev[0] * ev[0] + ev[1] * ev[1] + ev[2] * ev[2]);
  const double deg = 180.0 / pi;
  double raan = std::acos(n[0] / nn) * deg;
  if (n[1] < 0) raan = 360.0 - raan;
  double argp = std::acos((n[0] * ev[0] + n[1] * ev[1]) / (nn * e)) * deg;
  if (ev[2] < 0) argp = 360.0 - argp;
  return {1.0 / (2.0 / rn - v2 / mu), e, std::acos(h[2] / hn) * deg, raan, argp};
}

double angle_diff(double a, double b) { return std::remainder(a - b, 360.0); }

TEST(ProgramRun, DeltaIIIReachesAtLeast7500KgWithEveryElementOnTarget) {
  TempDir cwd, logs;
  const CliRun r = run_in(cwd.dir(), "run " + src + "/scenarios/earth/delta3_betts.yaml --quiet --out out --threads 1", logs);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto kv = key_values(cwd.dir() / "out/summary.csv");
  EXPECT_EQ(kv.at("status"), "ok");
  const double m_f = std::stod(kv.at("final_mass_kg"));
  // Betts' free-steering optimum is 7529.71 kg: a parametrised steering gets within 0.4 % of it
  // and cannot beat it by more than what the target tolerances allow (grams).
  EXPECT_GE(m_f, 7500.0);
  EXPECT_LE(m_f, 7529.71 + 1.0);
  // Stage 2 burns 110094 N at Isp 467.2131 s from 23464 kg at 261 s: m_f = 23464 − ṁ (t_f − 261).
  const double mdot = 110094.0 / (467.2131137105495 * g0), t_f = std::stod(kv.at("cutoff_s"));
  EXPECT_NEAR(m_f, 23464.0 - mdot * (t_f - 261.0), 1e-6);
  const Elements el = elements_of(final_state(cwd.dir() / "out/final_state.csv"), 3.986012e14);
  const double slack = 1e-3;  // optimiser.constraint_tolerance of the scenario, in the normalised units
  EXPECT_LE(std::abs(el.a - 24361140.0), 100.0 + slack * 1000.0) << el.a;
  EXPECT_LE(std::abs(el.e - 0.7308), 1e-5 + slack * 1e-3) << el.e;
  EXPECT_LE(std::abs(el.i_deg - 28.5), 0.01 + slack * 0.1) << el.i_deg;
  EXPECT_LE(std::abs(angle_diff(el.raan_deg, 269.8)), 0.01 + slack * 0.1) << el.raan_deg;
  EXPECT_LE(std::abs(angle_diff(el.argp_deg, 130.5)), 0.01 + slack * 0.1) << el.argp_deg;
  for (const char* c : {"semi_major_axis", "eccentricity", "inclination", "raan", "arg_periapsis"})
    for (const char* side : {"_max", "_min"})
      EXPECT_EQ(kv.at(std::string("constraint.") + c + side + ".status"), "ok") << c << side;
  const std::string params = trajopt::testing::slurp(cwd.dir() / "out/parameters.csv");
  EXPECT_NE(params.find("t2,"), std::string::npos) << params;
}

TEST(ProgramRun, LunarAscentDeltaVAgreesWithTheRocketEquationAndVisViva) {
  TempDir cwd, logs;
  const CliRun r = run_in(cwd.dir(), "run " + src + "/scenarios/moon/lunar_ascent.yaml --quiet --out out --threads 1", logs);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto kv = key_values(cwd.dir() / "out/summary.csv");
  const double m0 = 4700.0, m_f = std::stod(kv.at("final_mass_kg")), t_f = std::stod(kv.at("cutoff_s"));
  // One constant-thrust burn: m_f = m0 − T t_f/(g0 Isp).
  EXPECT_NEAR(m_f, m0 - 15600.0 * t_f / (g0 * 311.0), 1e-6);
  const double mu = 4.902800066e12, R = 1737.4e3;
  const auto f = final_state(cwd.dir() / "out/final_state.csv");
  const double rn = std::sqrt(f.at("x_m") * f.at("x_m") + f.at("y_m") * f.at("y_m") + f.at("z_m") * f.at("z_m"));
  const double v = std::sqrt(f.at("vx_mps") * f.at("vx_mps") + f.at("vy_mps") * f.at("vy_mps") + f.at("vz_mps") * f.at("vz_mps"));
  // Vis-viva with the target a = R + 50 km: the cutoff speed of the 15 x 85 km orbit at rn.
  const double a_t = R + 50e3;
  EXPECT_NEAR(v, std::sqrt(mu * (2.0 / rn - 1.0 / a_t)), 0.05);  // ±100 m in a is ±0.05 m/s here
  // The ideal Δv of the burn covers the orbital speed less the launch site's rotation speed,
  // plus gravity and steering losses of a few per cent (Apollo 11: about 1.85 km/s).
  const double dv = g0 * 311.0 * std::log(m0 / m_f);
  const double v_site = 2.6616995e-6 * R * std::cos(0.67 * pi / 180.0);
  EXPECT_GT(dv, v - v_site);
  EXPECT_LT(dv, 1.10 * (v - v_site));
  const Elements el = elements_of(f, mu);
  // Apsides 15 and 85 km within what the tolerances (a ± 100 m, e ± 1e-5) allow: Δr = Δa (1 ± e) ± a Δe.
  const double slack = 100.0 * 1.02 + a_t * 1e-5 + 1.0;
  EXPECT_NEAR(el.a * (1 - el.e) - R, 15e3, slack);
  EXPECT_NEAR(el.a * (1 + el.e) - R, 85e3, slack);
}

}  // namespace
