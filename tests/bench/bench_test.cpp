// `trajopt bench` (cpu_times.csv) on small cases:
//   * the real binary writes a well-formed cpu_times.csv (documented columns, one row per setting in
//     list order, finite CPU times with min ≤ median) and a summary.csv naming the reference and
//     the disagreement of the two reference candidates;
//   * final-state error falls monotonically as the tolerance tightens, for every adaptive method
//     (and each TSI order), on Kepler (one period) and mav_open_loop (V1);
//   * RK4's error falls ≈ 16× per halving of the step (4th order), i.e. the errors measure the
//     method, not the reference;
//   * the two reference candidates (DOPRI8(7) 1e-14 and TSI order 30 1e-15 — different methods)
//     agree far below the smallest error in the table, on an independent check: the analytic
//     Kepler solution;
//   * bad lists exit 2 with a clear message and write nothing.
// CPU times are never asserted beyond being finite and non-negative.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "mission/bench.hpp"
#include "mission/simple_systems.hpp"
#include "mission/stepper_factory.hpp"
#include "ode/two_body.hpp"
#include "output/csv.hpp"
#include "scenario/load.hpp"
#include "support/slurp.hpp"

namespace fs = std::filesystem;

namespace trajopt {
namespace {

std::string scenario_path(const std::string& name) {
  return std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/verification/" + name + ".yaml";
}

using trajopt::testing::slurp;
using scenario::Method;

struct BenchRun {
  int rc = -1;
  std::string log;
  fs::path out;
};

BenchRun run_bench(const std::string& args, const std::string& tag) {
  BenchRun r;
  r.out = fs::temp_directory_path() / ("trajopt_bench_" + tag + "_" + std::to_string(::getpid()));
  fs::remove_all(r.out);
  const std::string log = r.out.string() + ".log";
  const std::string cmd = std::string(TRAJOPT_EXE) + " bench " + args + " --out " + r.out.string() + " > " + log + " 2>&1";
  const int st = std::system(cmd.c_str());
  r.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.log = slurp(log);
  fs::remove(log);
  return r;
}

std::map<std::string, std::string> key_values(const output::CsvDocument& d) {
  std::map<std::string, std::string> kv;
  for (const auto& row : d.rows) kv[row.at(0)] = row.at(1);
  return kv;
}

TEST(BenchCli, WritesWellFormedTablesForKepler) {
  const BenchRun r = run_bench(scenario_path("kepler") +
                              " --integrators rk4,rkf45,rkf78,dopri87,tsi --steps 40,20 --tolerances 1e-6,1e-9"
                              " --orders 12,20 --repeat 3 --quiet",
                          "kepler");
  ASSERT_EQ(r.rc, 0) << r.log;
  EXPECT_TRUE(r.log.empty()) << "--quiet: " << r.log;
  const auto doc = output::parse_csv(slurp(r.out / "cpu_times.csv"));
  const std::vector<std::string> columns{"integrator", "order", "tolerance", "step_s", "repeats", "cpu_s_median",
                                         "cpu_s_min", "steps", "rhs_evaluations", "position_error_m",
                                         "velocity_error_mps", "mass_error_kg"};
  EXPECT_EQ(doc.header, columns);
  // rk4 × 2 steps, rkf45/rkf78/dopri87 × 2 tolerances, tsi × 2 orders × 2 tolerances, list order.
  const std::vector<std::string> expected{"rk4",     "rk4",     "rkf45", "rkf45", "rkf78", "rkf78",
                                          "dopri87", "dopri87", "tsi",   "tsi",   "tsi",   "tsi"};
  ASSERT_EQ(doc.rows.size(), expected.size());
  for (std::size_t i = 0; i < doc.rows.size(); ++i) {
    const auto& row = doc.rows[i];
    EXPECT_EQ(row[0], expected[i]);
    EXPECT_EQ(row[1].empty(), row[0] != "tsi") << "order only for TSI, row " << i;
    EXPECT_EQ(std::stoi(row[4]), 3);
    const double med = std::stod(row[5]), mn = std::stod(row[6]);
    EXPECT_TRUE(std::isfinite(med) && std::isfinite(mn) && mn >= 0.0 && mn <= med) << "row " << i;
    EXPECT_GT(std::stoll(row[7]), 0);
    EXPECT_GT(std::stoll(row[8]), 0);
    for (int c = 9; c < 12; ++c) EXPECT_TRUE(std::isfinite(std::stod(row[static_cast<std::size_t>(c)]))) << row[static_cast<std::size_t>(c)];
  }
  EXPECT_EQ(doc.rows[0][3], "40");
  EXPECT_EQ(doc.rows[1][3], "20");
  EXPECT_EQ(doc.rows[8][1], "12");
  EXPECT_EQ(doc.rows[10][1], "20");
  EXPECT_DOUBLE_EQ(std::stod(doc.rows[3][2]), 1e-9);

  const auto kv = key_values(output::parse_csv(slurp(r.out / "summary.csv")));
  EXPECT_EQ(kv.at("scenario"), "kepler");
  EXPECT_EQ(kv.at("command"), "bench");
  EXPECT_EQ(kv.at("status"), "ok");
  EXPECT_NE(kv.at("reference").find("dopri87"), std::string::npos);
  EXPECT_NE(kv.at("reference_cross_check").find("tsi order=30"), std::string::npos);
  const double dis = std::stod(kv.at("reference_disagreement_position_m"));
  EXPECT_TRUE(std::isfinite(dis));
  EXPECT_LT(dis, 1e-3);  // far below every error of the table (≥ metres at 1e-6/h = 40 s)
  EXPECT_EQ(kv.at("repeats"), "3");
  EXPECT_GE(std::stoi(kv.at("machine_nproc")), 1);
  EXPECT_FALSE(kv.at("machine_cpu_model").empty());
  fs::remove_all(r.out);
}

TEST(BenchCli, ProgressOnStderrUnlessQuiet) {
  const BenchRun r = run_bench(scenario_path("kepler") + " --integrators rkf78 --tolerances 1e-8 --repeat 1", "progress");
  ASSERT_EQ(r.rc, 0) << r.log;
  EXPECT_NE(r.log.find("[1/1] rkf78 tol=1e-08"), std::string::npos) << r.log;
  fs::remove_all(r.out);
}

struct BadCase {
  const char* args;
  const char* message;
};

class BenchBadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(BenchBadInput, ExitsTwoAndWritesNothing) {
  const BenchRun r = run_bench(scenario_path("kepler") + " " + GetParam().args, "bad");
  EXPECT_EQ(r.rc, 2) << r.log;
  EXPECT_NE(r.log.find(GetParam().message), std::string::npos) << r.log;
  EXPECT_FALSE(fs::exists(r.out)) << "nothing may be written";
  fs::remove_all(r.out);
}

INSTANTIATE_TEST_SUITE_P(
    Lists, BenchBadInput,
    ::testing::Values(BadCase{"--tolerances 1e-6,-1e-8", "--tolerances: tolerance must be > 0, got -1e-8"},
                      BadCase{"--tolerances 1e-6,abc", "--tolerances: 'abc' is not a number"},
                      BadCase{"--tolerances 0", "tolerance must be > 0"},
                      BadCase{"--orders 0", "--orders: TSI order must be an integer in 1"},
                      BadCase{"--orders 12.5", "--orders: '12.5' is neither an integer nor auto"},
                      BadCase{"--integrators rk4,rk5", "unknown integrator 'rk5'"},
                      BadCase{"--steps 0.1,-0.2", "--steps: step size must be > 0"},
                      BadCase{"--set integrator.tolerance=-1", "tolerance"},
                      BadCase{"--mode run", "needs an ascent scenario in parameter mode"}));

TEST(BenchCli, MissingScenarioExitsTwo) {
  const BenchRun r = run_bench("/nonexistent/scenario.yaml", "missing");
  EXPECT_EQ(r.rc, 2) << r.log;
  EXPECT_FALSE(fs::exists(r.out));
}

// ---- library level: accuracy behaviour --------------------------------------------------------
mission::BenchReport bench(const std::string& scenario, const mission::BenchGrid& grid, int repeat = 1) {
  const auto s = scenario::load_scenario(scenario_path(scenario));
  mission::BenchConfig cfg;
  cfg.repeat = repeat;
  return mission::run_bench(s, mission::bench_settings(grid), cfg);
}

// Rows of one method (and TSI order) are consecutive, tolerances decreasing. The error must not
// grow as the tolerance tightens, except by round-off of the final state (8 ulp of |r| ≈ 4e6 m,
// |v| ≈ 4e3 m/s): where every step is cut by events rather than by the error test, two tolerances
// take the same steps and give the same answer. Over the whole range it must fall at least 10×.
void expect_monotone_in_tolerance(const mission::BenchReport& rep) {
  constexpr double eps8 = 8.0 * 2.220446049250313e-16;
  std::size_t first = 0;
  for (std::size_t i = 1; i <= rep.rows.size(); ++i) {
    const bool group_ends = i == rep.rows.size() || rep.rows[i].setting.method != rep.rows[i - 1].setting.method ||
                            rep.rows[i].setting.order != rep.rows[i - 1].setting.order;
    if (group_ends) {
      const auto& lo = rep.rows[first];
      const auto& hi = rep.rows[i - 1];
      EXPECT_LT(10.0 * hi.row.position_error_m, lo.row.position_error_m) << lo.setting.label() << " → " << hi.setting.label();
      first = i;
      continue;
    }
    const auto& a = rep.rows[i - 1];
    const auto& b = rep.rows[i];
    ASSERT_TRUE(a.ok && b.ok) << a.message << b.message;
    ASSERT_LT(b.setting.tolerance, a.setting.tolerance);
    EXPECT_LE(b.row.position_error_m, a.row.position_error_m + eps8 * 4e6) << a.setting.label() << " → " << b.setting.label();
    EXPECT_LE(b.row.velocity_error_mps, a.row.velocity_error_mps + eps8 * 4e3) << a.setting.label() << " → " << b.setting.label();
  }
}

TEST(BenchLibrary, ErrorDecreasesWithToleranceOnKepler) {
  const auto rep = bench("kepler", {{Method::rkf45, Method::rkf78, Method::dopri87, Method::tsi}, {12, 20}, {1e-6, 1e-8, 1e-10}, {}});
  ASSERT_TRUE(rep.reference.ok);
  ASSERT_EQ(rep.rows.size(), 3u * 3u + 2u * 3u);
  expect_monotone_in_tolerance(rep);
}

TEST(BenchLibrary, OrderAutoIsTheOrderFromTheTolerance) {
  // --orders auto benches integrator.order: auto; its row is labelled "auto" and is the same
  // propagation as the explicit order that auto picks for that tolerance (Jorba & Zou).
  const double tol = 1e-10;
  const auto rep_auto = bench("kepler", {{Method::tsi}, {0}, {tol}, {}});
  ASSERT_EQ(rep_auto.rows.size(), 1u);
  EXPECT_EQ(rep_auto.rows[0].row.order, "auto");
  scenario::Integrator ig = scenario::load_scenario(scenario_path("kepler")).integrator;
  ig.method = scenario::Method::tsi;
  ig.order = 0;
  ig.rtol = 1e-10;
  const int k = mission::effective_tsi_order(ig);
  ASSERT_GT(k, 1);
  const auto rep_k = bench("kepler", {{Method::tsi}, {k}, {tol}, {}});
  ASSERT_EQ(rep_k.rows.size(), 1u);
  EXPECT_EQ(rep_auto.rows[0].row.steps, rep_k.rows[0].row.steps);
  EXPECT_EQ(rep_auto.rows[0].row.position_error_m, rep_k.rows[0].row.position_error_m);
}

TEST(BenchLibrary, ErrorDecreasesWithToleranceOnMavOpenLoop) {
  // V1 has many events in 60 s: at loose tolerances RKF7(8)'s steps are all cut by events (the
  // error test does not bind), so its error only starts to fall below 1e-9.
  const auto rep =
      bench("mav_open_loop", {{Method::rkf45, Method::rkf78, Method::dopri87, Method::tsi}, {15}, {1e-6, 1e-8, 1e-10, 1e-12}, {}});
  ASSERT_TRUE(rep.reference.ok);
  EXPECT_EQ(rep.system, "ascent (explicit)");
  expect_monotone_in_tolerance(rep);
}

void expect_fourth_order(const mission::BenchReport& rep) {
  ASSERT_GE(rep.rows.size(), 3u);
  for (std::size_t i = 1; i < rep.rows.size(); ++i) {
    const double ratio = rep.rows[i - 1].row.position_error_m / rep.rows[i].row.position_error_m;
    ASSERT_DOUBLE_EQ(rep.rows[i - 1].setting.step_s, 2.0 * rep.rows[i].setting.step_s);
    // Halving h divides a 4th-order global error by 16; allow the pre-asymptotic spread.
    EXPECT_GT(ratio, 12.0) << rep.rows[i - 1].setting.label() << " → " << rep.rows[i].setting.label();
    EXPECT_LT(ratio, 20.0) << rep.rows[i - 1].setting.label() << " → " << rep.rows[i].setting.label();
  }
}

TEST(BenchLibrary, Rk4ErrorFallsSixteenfoldPerHalvingOnKepler) {
  expect_fourth_order(bench("kepler", {{Method::rk4}, {}, {}, {80, 40, 20, 10}}));
}

TEST(BenchLibrary, Rk4ErrorFallsSixteenfoldPerHalvingOnMavOpenLoop) {
  expect_fourth_order(bench("mav_open_loop", {{Method::rk4}, {}, {}, {3.2, 1.6, 0.8}}));
}

TEST(BenchLibrary, ReferenceCandidatesAgreeWithTheAnalyticKeplerSolution) {
  const auto s = scenario::load_scenario(scenario_path("kepler"));
  const auto rep = bench("kepler", {{Method::rkf78}, {}, {1e-6}, {}});
  ASSERT_TRUE(rep.reference.ok);
  EXPECT_EQ(rep.reference.used, "primary");
  const ode::TwoBodySystem sys(mission::two_body_config(s));
  const auto exact = sys.analytic_state(rep.reference.primary.t_s);
  for (const auto* f : {&rep.reference.primary, &rep.reference.secondary}) {
    ASSERT_TRUE(f->ok) << f->message;
    const double dp = std::hypot(f->position_m[0] - exact.r.x, f->position_m[1] - exact.r.y, f->position_m[2] - exact.r.z);
    EXPECT_LT(dp, 1e-4) << "reference vs analytic Kepler after one period";
  }
  EXPECT_LT(rep.reference.candidates_difference.position_m, 1e-4);
  // The table's errors are then those of the benched setting: at 1e-6, metres.
  EXPECT_GT(rep.rows.at(0).row.position_error_m, 100.0 * rep.reference.candidates_difference.position_m);
}

TEST(BenchLibrary, FailedSettingIsRecordedAndTheBenchGoesOn) {
  // Step budget of 20 accepted steps: RK4 with h = 1 s cannot finish one Kepler period (≈ 7400 s).
  auto s = scenario::load_scenario(scenario_path("kepler"), {"integrator.max_steps=20"});
  mission::BenchConfig cfg;
  cfg.repeat = 1;
  const auto rep = mission::run_bench(s, mission::bench_settings({{scenario::Method::rk4, scenario::Method::tsi}, {20}, {1e-6}, {1.0}}), cfg);
  ASSERT_EQ(rep.rows.size(), 2u);
  EXPECT_FALSE(rep.rows[0].ok);
  EXPECT_EQ(rep.rows[0].status, "max_steps");
  EXPECT_TRUE(std::isnan(rep.rows[0].row.position_error_m));
  EXPECT_GE(rep.failed, 1);
}

TEST(BenchLibrary, DefaultListsCoverTheSeedsRange) {
  const auto st = mission::bench_settings({});
  // rk4 × 4 steps + 3 adaptive × 5 tolerances + tsi × 5 orders × 5 tolerances
  EXPECT_EQ(st.size(), 4u + 15u + 25u);
  EXPECT_EQ(st.front().method, scenario::Method::rk4);
  EXPECT_DOUBLE_EQ(st.front().step_s, 1.0);
  EXPECT_EQ(st.back().method, scenario::Method::tsi);
  EXPECT_EQ(st.back().order, 30);
  EXPECT_DOUBLE_EQ(st.back().tolerance, 1e-14);
}

}  // namespace
}  // namespace trajopt
