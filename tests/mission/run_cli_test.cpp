// `trajopt run` as users drive it (docs/formulation.md): the baseline reaches the target orbit with a
// small fixed-seed budget, results are bit-identical across runs and thread counts, SIGINT
// writes the best so far and exits 130, an unreachable target exits 1 with status infeasible.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "output/csv.hpp"
#include "scenario/ascent_parameters.hpp"
#include "support/slurp.hpp"
#include "support/steps_csv.hpp"

namespace fs = std::filesystem;

namespace {

const std::string baseline = std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/mav_baseline.yaml";
// A small budget that still finds the optimum's basin: a few funnels of SLSQP.
const std::vector<std::string> small = {"--seed", "3", "--set", "optimiser.hops=12", "--set", "optimiser.chains=2",
                                        "--set", "optimiser.max_wall_s=600"};

using trajopt::testing::slurp;

class Dir {
 public:
  Dir() {
    static std::atomic<int> n{0};
    path_ = fs::temp_directory_path() / ("trajopt_run_" + std::to_string(::getpid()) + "_" + std::to_string(n++));
    fs::remove_all(path_);
  }
  ~Dir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// fork/exec of the binary with stdout/stderr to files; returns the pid.
pid_t spawn(const std::vector<std::string>& args, const fs::path& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::vector<char*> argv;
    std::string exe = TRAJOPT_EXE;
    argv.push_back(exe.data());
    std::vector<std::string> copy = args;
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    std::FILE* f = std::fopen(log.c_str(), "w");
    if (f) {
      ::dup2(::fileno(f), 1);
      ::dup2(::fileno(f), 2);
    }
    ::execv(exe.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

int wait_exit(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

int run(std::vector<std::string> args, const fs::path& out) {
  args.insert(args.begin(), {"run", baseline, "--quiet", "--out", out.string()});
  return wait_exit(spawn(args, out.string() + ".log"));
}

std::map<std::string, std::string> summary(const fs::path& dir) {
  std::map<std::string, std::string> kv;
  for (const auto& row : trajopt::output::parse_csv(slurp(dir / "summary.csv")).rows) kv[row[0]] = row[1];
  return kv;
}

void expect_all_files(const fs::path& dir) {
  for (const char* f : {"summary.csv", "parameters.csv", "trajectory.csv", "events.csv", "final_state.csv", "mbh_log.csv"})
    EXPECT_TRUE(fs::exists(dir / f)) << f << " missing in " << dir;
}

// One run shared by the tests that only read its results (with steps.csv).
const fs::path& reference_run() {
  static Dir dir;
  std::vector<std::string> args = small;
  args.insert(args.end(), {"--set", "output.steps=true"});
  static const int code = run(args, dir.path());
  EXPECT_EQ(code, 0) << slurp(dir.path().string() + ".log");
  return dir.path();
}

TEST(RunCli, BaselineReachesTheTargetOrbit) {
  const fs::path& out = reference_run();
  expect_all_files(out);
  auto kv = summary(out);
  EXPECT_EQ(kv["status"], "ok");
  EXPECT_EQ(kv["feasible"], "true");
  // The baseline target: 460 × 580 km within 1 km, 45° ± 0.2°.
  EXPECT_NEAR(std::stod(kv["final_periapsis_altitude_m"]), 460e3, 1e3);
  EXPECT_NEAR(std::stod(kv["final_apoapsis_altitude_m"]), 580e3, 1e3);
  EXPECT_NEAR(std::stod(kv["final_inclination_deg"]), 45.0, 0.2 + 1e-3);
  // GLOM = payload + inert + per-stage propellant + reserve, and the reserve covers the burn.
  const double glom = std::stod(kv["GLOM_kg"]);
  EXPECT_NEAR(glom, 50.0 + std::stod(kv["stage1_propellant_kg"]) + std::stod(kv["stage2_propellant_kg"]) +
                        std::stod(kv["insertion_reserve_kg"]),
              1e-9);
  EXPECT_LE(std::stod(kv["insertion_propellant_kg"]), std::stod(kv["insertion_reserve_kg"]) + 1e-3);
  EXPECT_GT(std::stod(kv["propagations"]), 0);
  EXPECT_EQ(kv["propagations"], std::to_string(std::stoll(kv["propagations"])));
  for (const char* k : {"objective", "constraint_violation", "hops", "local_solves", "propagations_per_s", "cpu_s",
                        "wall_s", "integrator", "order", "tolerance", "seed", "chains", "insertion_delta_v_mps"})
    EXPECT_TRUE(kv.count(k)) << k;
  EXPECT_EQ(kv["seed"], "3");
  // The final state is in the achieved orbit: after the burn, last trajectory row.
  const auto fs_doc = trajopt::output::parse_csv(slurp(out / "final_state.csv"));
  ASSERT_EQ(fs_doc.rows.size(), 1u);
  const auto traj = trajopt::output::parse_csv(slurp(out / "trajectory.csv"));
  EXPECT_EQ(traj.rows.back()[0], fs_doc.rows[0][0]);
  EXPECT_NE(slurp(out / "events.csv").find("apoapsis+insertion"), std::string::npos);
  // steps.csv (output.steps): the steps of the best trajectory's propagation, from the pad to
  // the insertion, stopping at each of its events.
  std::vector<double> event_times;
  for (const auto& row : trajopt::output::parse_csv(slurp(out / "events.csv")).rows) event_times.push_back(std::stod(row[0]));
  trajopt::testing::expect_steps_tile_the_run(trajopt::output::parse_csv(slurp(out / "steps.csv")), 0.0,
                                              std::stod(fs_doc.rows[0][0]), event_times);
  // parameters.csv: every ascent parameter + the reserve; mbh_log.csv: one row per local solve.
  const auto params = trajopt::output::parse_csv(slurp(out / "parameters.csv"));
  EXPECT_EQ(params.rows.size(), trajopt::scenario::ascent_parameter_count + 1);
  const auto log = trajopt::output::parse_csv(slurp(out / "mbh_log.csv"));
  EXPECT_EQ(std::to_string(log.rows.size()), kv["local_solves"]);
}

TEST(RunCli, BitIdenticalAcrossRunsAndThreadCounts) {
  const fs::path& ref = reference_run();
  Dir one, two;
  std::vector<std::string> a = small, b = small;
  a.insert(a.end(), {"--threads", "1"});
  b.insert(b.end(), {"--threads", "2"});
  ASSERT_EQ(run(a, one.path()), 0);
  ASSERT_EQ(run(b, two.path()), 0);
  EXPECT_EQ(slurp(ref / "parameters.csv"), slurp(one.path() / "parameters.csv"));
  EXPECT_EQ(slurp(one.path() / "parameters.csv"), slurp(two.path() / "parameters.csv"));
  EXPECT_EQ(slurp(one.path() / "final_state.csv"), slurp(two.path() / "final_state.csv"));
}

TEST(RunCli, PropagateWithTheRunsParametersReproducesItsFinalState) {
  // parameters.csv round-trips %.17g, so `propagate --params` flies exactly the same ascent.
  const fs::path& ref = reference_run();
  Dir out;
  const int code = wait_exit(spawn({"propagate", baseline, "--quiet", "--params", (ref / "parameters.csv").string(),
                                    "--out", out.path().string()},
                                   out.path().string() + ".log"));
  ASSERT_EQ(code, 0) << slurp(out.path().string() + ".log");
  EXPECT_EQ(slurp(ref / "final_state.csv"), slurp(out.path() / "final_state.csv"));
  EXPECT_EQ(summary(ref)["GLOM_kg"], summary(out.path())["GLOM_kg"]);
}

// Starts trajopt with `args` (log beside `out`), sends `sig` after `after_ms`, and returns its
// exit code (-1 if the signal could not be sent) and how long it took to exit after the signal.
struct Interrupted {
  int code = -1;
  double exit_s = 0;
};
Interrupted interrupt(const std::vector<std::string>& args, const fs::path& out, int after_ms, int sig) {
  const pid_t pid = spawn(args, out.string() + ".log");
  std::this_thread::sleep_for(std::chrono::milliseconds(after_ms));
  Interrupted r;
  const bool sent = ::kill(pid, sig) == 0;
  EXPECT_TRUE(sent);
  const auto t0 = std::chrono::steady_clock::now();
  const int code = wait_exit(pid);
  r.exit_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.code = sent ? code : -1;
  return r;
}

TEST(RunCli, SigintWritesTheBestSoFarAndExits130) {
  Dir out;
  // A budget that cannot finish before the signal: 10^5 hops, 10 minutes.
  const auto r = interrupt({"run", baseline, "--quiet", "--out", out.path().string(), "--set", "optimiser.hops=100000",
                            "--set", "optimiser.max_wall_s=600"},
                           out.path(), 1500, SIGINT);
  EXPECT_EQ(r.code, 130) << slurp(out.path().string() + ".log");
  EXPECT_LT(r.exit_s, 30.0);
  expect_all_files(out.path());
  EXPECT_EQ(summary(out.path())["status"], "interrupted");
}

TEST(RunCli, SigtermAlsoStops) {
  Dir out;
  const auto r = interrupt({"run", baseline, "--quiet", "--out", out.path().string(), "--set", "optimiser.hops=100000",
                            "--set", "optimiser.max_wall_s=600"},
                           out.path(), 1000, SIGTERM);
  EXPECT_EQ(r.code, 130);
  expect_all_files(out.path());
}

TEST(RunCli, SigintStopsAPropagateWhereItIs) {
  // A propagation that would take minutes (Kepler, 100 periods, RK4 at 1 ms): SIGINT ends it at
  // the current step; the files show how far it got, status interrupted, exit 130.
  Dir out;
  const std::string kepler = std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/verification/kepler_100.yaml";
  const auto r = interrupt({"propagate", kepler, "--quiet", "--out", out.path().string(), "--set",
                            "integrator.method=rk4", "--set", "integrator.step_s=0.001", "--set",
                            "integrator.max_steps=1000000000", "--set", "output.sample_step_s=1000"},
                           out.path(), 700, SIGINT);
  EXPECT_EQ(r.code, 130) << slurp(out.path().string() + ".log");
  auto kv = summary(out.path());
  EXPECT_EQ(kv["status"], "interrupted");
  EXPECT_EQ(kv["propagation_status"], "interrupted");
  const double t = std::stod(kv["final_time_s"]);
  EXPECT_GT(t, 0.0);
  EXPECT_LT(t, 100 * 5400.0);  // far from the end (100 periods of a ~1.5 h orbit)
  for (const char* f : {"trajectory.csv", "events.csv", "final_state.csv", "parameters.csv"})
    EXPECT_TRUE(fs::exists(out.path() / f)) << f;
}

TEST(RunCli, SigtermStopsABenchWithTheSettingsDone) {
  Dir out;
  const std::string v2 = std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/verification/mav_two_stage_gravity_turn.yaml";
  const auto r = interrupt({"bench", v2, "--quiet", "--out", out.path().string(), "--repeat", "3000"}, out.path(),
                           1500, SIGTERM);
  EXPECT_EQ(r.code, 130) << slurp(out.path().string() + ".log");
  auto kv = summary(out.path());
  EXPECT_EQ(kv["status"], "interrupted");
  const auto rows = trajopt::output::parse_csv(slurp(out.path() / "cpu_times.csv")).rows;
  EXPECT_EQ(std::to_string(rows.size()), kv["settings"]);
  for (const auto& r : rows) EXPECT_EQ(r.at(4), "3000") << "only complete settings are written";
}

TEST(RunCli, UnreachableTargetIsInfeasibleExit1FilesWritten) {
  Dir out;
  const int code = run({"--set", "target.periapsis_altitude_m=5e7", "--set", "target.apoapsis_altitude_m=5e7", "--set",
                        "optimiser.hops=4"},
                       out.path());
  EXPECT_EQ(code, 1) << slurp(out.path().string() + ".log");
  expect_all_files(out.path());
  auto kv = summary(out.path());
  EXPECT_EQ(kv["status"], "infeasible");
  EXPECT_EQ(kv["feasible"], "false");
  // Which constraint is missed, in its own unit: the coast apoapsis against the 50 000 km target.
  EXPECT_EQ(kv["constraint.coast_apoapsis_altitude.target"], "50000");
  EXPECT_EQ(kv["constraint.coast_apoapsis_altitude.unit"], "km");
  EXPECT_NE(kv["constraint.coast_apoapsis_altitude.status"], "ok");
}

TEST(RunCli, ChainsThatDisagreeAreReported) {
  // Two chains of one local solve each: summary.csv gives the best and the worst chain's
  // objective as mbh_log.csv shows them (each chain's lowest feasible local objective), and
  // stderr warns exactly when they differ by more than 0.1 % or a chain found no feasible point.
  int warned = 0;
  for (const char* seed : {"1", "5"}) {
    SCOPED_TRACE(std::string("seed ") + seed);
    Dir out;
    const int code = run({"--seed", seed, "--set", "optimiser.hops=2", "--set", "optimiser.chains=2"}, out.path());
    ASSERT_EQ(code, 0) << slurp(out.path().string() + ".log");
    std::map<std::string, double> best;  // chain → lowest feasible local objective
    for (const auto& row : trajopt::output::parse_csv(slurp(out.path() / "mbh_log.csv")).rows)
      if (row.at(5) == "true") {
        const double f = std::stod(row.at(3));
        if (!best.count(row.at(1)) || f < best[row.at(1)]) best[row.at(1)] = f;
      }
    auto kv = summary(out.path());
    ASSERT_EQ(kv["chains_feasible"], std::to_string(best.size()));
    ASSERT_GE(best.size(), 1u);
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    for (const auto& [chain, f] : best) lo = std::min(lo, f), hi = std::max(hi, f);
    EXPECT_EQ(std::stod(kv["chain_best_objective"]), lo);
    EXPECT_EQ(std::stod(kv["chain_worst_objective"]), hi);
    EXPECT_NEAR(std::stod(kv["chain_worst_GLOM_kg"]), 100 * hi, 1e-12 * hi);
    EXPECT_NEAR(std::stod(kv["chain_spread_relative"]), (hi - lo) / lo, 1e-15);
    EXPECT_EQ(kv["chain_spread_threshold"], "0.001");
    const bool disagree = (hi - lo) / lo > 1e-3 || best.size() < 2;
    const std::string log = slurp(out.path().string() + ".log");
    EXPECT_EQ(log.find("warning: mav_baseline: the chains disagree: ") != std::string::npos, disagree) << log;
    if (best.size() < 2) {
      EXPECT_NE(log.find("1 of 2 chains found no feasible point"), std::string::npos) << log;
    }
    if ((hi - lo) / lo > 1e-3) {
      EXPECT_NE(log.find("(threshold 0.1 %)"), std::string::npos) << log;
    }
    warned += disagree;
  }
  EXPECT_GE(warned, 1) << "neither case makes the chains disagree: the warning is not exercised";
}

TEST(RunCli, InvalidInputExits2AndWritesNothing) {
  Dir out;
  EXPECT_EQ(run({"--set", "optimiser.hops=0"}, out.path()), 2);
  EXPECT_FALSE(fs::exists(out.path()));
  // An explicit-mode scenario has nothing to optimise.
  const int code = wait_exit(spawn({"run", std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/verification/mav_open_loop.yaml",
                                    "--quiet", "--out", out.path().string()},
                                   fs::temp_directory_path() / "trajopt_run_invalid.log"));
  EXPECT_EQ(code, 2);
  EXPECT_FALSE(fs::exists(out.path()));
}

}  // namespace
