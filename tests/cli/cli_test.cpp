// The real binary, as users and scripts drive it: exit codes (SPEC §2), messages on stderr that
// name file, line and key, nothing written on invalid input, stdout/stderr discipline, the
// result files and their columns (SPEC §3), and the falling-body check of seed-000 Table 8.1
// read back from trajectory.csv.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "output/csv.hpp"
#include "output/result_tables.hpp"
#include "support/slurp.hpp"
#include "support/steps_csv.hpp"

namespace fs = std::filesystem;

namespace {

const std::string src = TRAJOPT_SOURCE_DIR;

struct Run {
  int code = -1;
  std::string out, err;
};

class Sandbox {
 public:
  Sandbox() {
    static std::atomic<int> n{0};
    dir_ = fs::temp_directory_path() / ("trajopt_cli_" + std::to_string(::getpid()) + "_" + std::to_string(n++));
    fs::create_directories(dir_);
  }
  ~Sandbox() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  fs::path path(const std::string& n) const { return dir_ / n; }
  std::string write(const std::string& n, const std::string& text) const {
    std::ofstream(dir_ / n, std::ios::binary) << text;
    return (dir_ / n).string();
  }
  Run run(const std::string& args) const {
    const std::string out = (dir_ / "stdout.txt").string(), err = (dir_ / "stderr.txt").string();
    const std::string cmd = std::string(TRAJOPT_EXE) + " " + args + " > " + out + " 2> " + err;
    const int rc = std::system(cmd.c_str());
    Run r;
    r.code = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
  }
  static std::string slurp(const fs::path& p) { return trajopt::testing::slurp(p); }

 private:
  fs::path dir_;
};

bool contains(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }

// summary.csv as key → value.
std::map<std::string, std::string> summary_of(const fs::path& dir) {
  std::map<std::string, std::string> kv;
  for (const auto& row : trajopt::output::parse_csv(Sandbox::slurp(dir / "summary.csv")).rows) kv[row[0]] = row[1];
  return kv;
}

// parameters.csv with one row's value replaced (the row named `name`).
std::string with_parameter(const std::string& csv, const std::string& name, const std::string& value) {
  std::istringstream in(csv);
  std::string line, out;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.rfind(name + ",", 0) == 0) line = name + "," + value + line.substr(line.find(',', name.size() + 1));
    out += line + "\r\n";
  }
  return out;
}

TEST(Cli, HelpAndVersionExitZeroOnStdout) {
  Sandbox sb;
  auto r = sb.run("--help");
  EXPECT_EQ(r.code, 0);
  EXPECT_TRUE(contains(r.out, "propagate"));
  EXPECT_TRUE(r.err.empty());
  r = sb.run("--version");
  EXPECT_EQ(r.code, 0);
  EXPECT_TRUE(contains(r.out, "trajopt "));
}

TEST(Cli, UsageErrorsExitTwo) {
  Sandbox sb;
  EXPECT_EQ(sb.run("").code, 2);
  EXPECT_EQ(sb.run("frobnicate").code, 2);
  EXPECT_EQ(sb.run("propagate").code, 2);  // missing scenario
  const auto r = sb.run("propagate " + src + "/scenarios/verification/kepler.yaml --no-such-flag");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(r.out.empty());
  EXPECT_FALSE(r.err.empty());
}

// A bad scenario: exit 2, "file:line: key: message" on stderr, nothing on stdout, no files.
void expect_rejected(const Sandbox& sb, const std::string& command, const std::string& scenario,
                     const std::string& extra, const std::string& expected_message) {
  const fs::path out = sb.path("out_" + command);
  const auto r = sb.run(command + " " + scenario + " --out " + out.string() + " " + extra);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, expected_message)) << "stderr: " << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_FALSE(fs::exists(out)) << "wrote into " << out;
}

TEST(Cli, UnknownCommandIsNamed) {
  Sandbox sb;
  const auto r = sb.run("frobnicate " + src + "/scenarios/mav_baseline.yaml");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "unknown command 'frobnicate'")) << r.err;
  EXPECT_TRUE(contains(r.err, "run, propagate, bench")) << r.err;
  EXPECT_TRUE(r.out.empty());
}

TEST(Cli, ShortRunsPrintNoProgressLines) {
  // SPEC §2: progress for anything longer than a second, at most one line per second; a
  // two-hop run prints only its closing lines.
  Sandbox sb;
  const auto r = sb.run("run " + src + "/scenarios/mav_baseline.yaml --set optimiser.hops=2 --out " + sb.path("r").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(contains(r.err, "MBH hop ")) << r.err;
  EXPECT_TRUE(contains(r.err, "run mav_baseline: feasible")) << r.err;
}

TEST(Cli, LongPropagationsShowProgress) {
  // SPEC §2: progress on stderr for anything longer than a second. Kepler over 100 periods with
  // RK4 at 0.02 s (37 M steps, several seconds): at least one "t = … of …" line, none with --quiet.
  Sandbox sb;
  const std::string args = "propagate " + src + "/scenarios/verification/kepler_100.yaml --set integrator.method=rk4 "
                           "--set integrator.step_s=0.02 --set integrator.max_steps=100000000 "
                           "--set output.sample_step_s=10000 --out " + sb.path("k").string();
  const auto loud = sb.run(args);
  ASSERT_EQ(loud.code, 0) << loud.err;
  const double wall = std::stod(summary_of(sb.path("k"))["wall_s"]);
  ASSERT_GT(wall, 1.2) << "the case must take longer than a second to test this";
  EXPECT_TRUE(contains(loud.err, "propagate kepler_100: t = ")) << loud.err;
  const auto quiet = sb.run(args + " --quiet");
  ASSERT_EQ(quiet.code, 0) << quiet.err;
  EXPECT_TRUE(quiet.err.empty()) << quiet.err;
}

TEST(Cli, BadScenarioNamesFileLineKeyAndWritesNothing) {
  Sandbox sb;
  const std::string bad = sb.write("bad.yaml",
                                   "name: bad\nkind: kepler\ninclude: " + src +
                                       "/configs/mars.yaml\npropagation:\n  kepler:\n    periapsis_altitude_m: 460e3\n"
                                       "    apoapsis_altitude_m: 580e3\n    inclination_deg: 45\nintegrator:\n  method: rk5\n");
  const std::string msg = "bad.yaml:10: integrator.method: unknown integrator method 'rk5'; did you mean 'rk4'?";
  for (const char* cmd : {"propagate", "run", "bench"}) expect_rejected(sb, cmd, bad, "", msg);
  const auto r = sb.run("check " + bad);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, msg)) << r.err;
}

TEST(Cli, BadSetOverrideIsRejected) {
  Sandbox sb;
  expect_rejected(sb, "propagate", src + "/scenarios/verification/kepler.yaml", "--set integrator.tolerance=-1",
                  "--set integrator.tolerance=-1: integrator.tolerance:");
  expect_rejected(sb, "propagate", src + "/scenarios/verification/kepler.yaml", "--set integrator.metod=rk4",
                  "did you mean 'method'?");
}

TEST(Cli, MissingScenarioFileIsRejected) {
  Sandbox sb;
  expect_rejected(sb, "propagate", sb.path("nope.yaml").string(), "", "nope.yaml");
}

TEST(Cli, CheckPrintsIdenticalResolvedScenarioForYamlAndIni) {
  Sandbox sb;
  const auto y = sb.run("check " + src + "/scenarios/mav_baseline.yaml");
  const auto i = sb.run("check " + src + "/scenarios/mav_baseline.ini");
  ASSERT_EQ(y.code, 0) << y.err;
  ASSERT_EQ(i.code, 0) << i.err;
  EXPECT_EQ(y.out, i.out);
  EXPECT_TRUE(contains(y.out, "name: \"mav_baseline\""));
  // check's output is itself a valid scenario that resolves to the same text.
  const std::string again = sb.write("resolved.yaml", y.out);
  EXPECT_EQ(sb.run("check " + again).out, y.out);
}

TEST(Cli, PropagateWritesTheSpecFilesWithTheirColumns) {
  Sandbox sb;
  const fs::path out = sb.path("v1");
  const auto r = sb.run("propagate " + src + "/scenarios/verification/mav_open_loop.yaml --quiet --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << "--quiet must silence stderr: " << r.err;
  EXPECT_TRUE(r.out.empty()) << "results never go to stdout";
  const auto traj = trajopt::output::parse_csv(Sandbox::slurp(out / "trajectory.csv"));
  EXPECT_EQ(traj.header, trajopt::output::trajectory_columns());
  EXPECT_GT(traj.rows.size(), 60u);  // 1 s grid over 60 s plus event instants
  const auto fin = trajopt::output::parse_csv(Sandbox::slurp(out / "final_state.csv"));
  EXPECT_EQ(fin.header, trajopt::output::trajectory_columns());
  ASSERT_EQ(fin.rows.size(), 1u);
  EXPECT_EQ(fin.rows[0][0], "60");
  EXPECT_EQ(trajopt::output::parse_csv(Sandbox::slurp(out / "events.csv")).header,
            (std::vector<std::string>{"t_s", "event", "detail"}));
  EXPECT_EQ(trajopt::output::parse_csv(Sandbox::slurp(out / "parameters.csv")).header,
            (std::vector<std::string>{"name", "value", "lower", "upper", "unit", "active"}));
  const auto sum = trajopt::output::parse_csv(Sandbox::slurp(out / "summary.csv"));
  EXPECT_EQ(sum.header, (std::vector<std::string>{"key", "value"}));
  bool has_status = false;
  for (const auto& row : sum.rows) has_status |= row[0] == "status" && row[1] == "ok";
  EXPECT_TRUE(has_status);
  for (const auto& e : fs::directory_iterator(out))
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << "temporary left: " << e.path();
}

TEST(Cli, PropagateOfAnAscentSaysWhetherItInserted) {
  // SPEC §2: exit 1 when the run finished but failed, files still written. An ascent that
  // stops with the insertion burn fails when it never gets there, or when the burn needs more
  // propellant than it carries (it then burns what there is); the target constraints are
  // reported as `feasible` / `constraint_violation`, as `run` reports them.
  Sandbox sb;
  const std::string base = "propagate " + src + "/scenarios/mav_baseline.yaml --quiet --out ";
  const auto nominal = sb.run(base + sb.path("nominal").string());
  ASSERT_EQ(nominal.code, 0) << nominal.err;
  auto kv = summary_of(sb.path("nominal"));
  EXPECT_EQ(kv["status"], "ok");
  EXPECT_EQ(kv["insertion"], "done");
  EXPECT_EQ(kv["feasible"], "false");  // the hand-made nominal misses the 460 km periapsis
  EXPECT_GT(std::stod(kv["constraint_violation"]), 1.0);
  EXPECT_EQ(std::stod(kv["objective"]), std::stod(kv["GLOM_kg"]) / 100.0);
  // The self-consistent reserve covers the burn: nothing short, the dry mass 25 kg kept.
  EXPECT_LE(std::fabs(std::stod(kv["insertion_reserve_kg"]) - std::stod(kv["insertion_propellant_kg"])), 1e-9);
  EXPECT_LT(std::stod(kv["insertion_shortfall_kg"]), 1e-9);  // round-off at most

  // Too little stage-1 burn: it falls back (impact).
  const auto impact = sb.run(base + sb.path("impact").string() +
                             " --set ascent_parameters.t_1.value=5 --set ascent_parameters.t_1.lower=1");
  EXPECT_EQ(impact.code, 1) << impact.err;
  kv = summary_of(sb.path("impact"));
  EXPECT_EQ(kv["status"], "no_insertion");
  EXPECT_NE(kv["failure"].find("impact"), std::string::npos) << kv["failure"];
  EXPECT_TRUE(fs::exists(sb.path("impact") / "final_state.csv"));

  // A 0.1 kg reserve where the burn needs more: all 0.1 kg burned, the vehicle left at its dry
  // mass (payload 5 + stage-2 inert 20 kg), never below it.
  const std::string params = sb.write(
      "small.csv", with_parameter(Sandbox::slurp(sb.path("nominal") / "parameters.csv"), "insertion_reserve_kg", "0.1"));
  const auto small = sb.run(base + sb.path("small").string() + " --params " + params);
  EXPECT_EQ(small.code, 1) << small.err;
  kv = summary_of(sb.path("small"));
  EXPECT_EQ(kv["status"], "insufficient_reserve");
  EXPECT_EQ(kv["insertion"], "short of propellant");
  const double needed = std::stod(kv["insertion_propellant_kg"]);
  ASSERT_GT(needed, 0.1);
  EXPECT_NEAR(std::stod(kv["insertion_shortfall_kg"]), needed - 0.1, 1e-12);
  const auto fin = trajopt::output::parse_csv(Sandbox::slurp(sb.path("small") / "final_state.csv"));
  EXPECT_EQ(std::stod(fin.rows.at(0).at(7)), 25.0);  // mass_kg
}

TEST(Cli, PropagateParamsAreValidated) {
  // --params: an unknown name or an active parameter outside the scenario's bounds is invalid
  // input: exit 2, file and line named, nothing written.
  Sandbox sb;
  const std::string base = "propagate " + src + "/scenarios/mav_baseline.yaml --quiet --out ";
  ASSERT_EQ(sb.run(base + sb.path("nominal").string()).code, 0);
  const std::string csv = Sandbox::slurp(sb.path("nominal") / "parameters.csv");
  std::string renamed = csv;
  renamed.replace(renamed.find("\nt_v,"), 5, "\nt_vv,");
  const auto unknown = sb.run(base + sb.path("u").string() + " --params " + sb.write("u.csv", renamed));
  EXPECT_EQ(unknown.code, 2);
  EXPECT_TRUE(contains(unknown.err, "u.csv:2:")) << unknown.err;
  EXPECT_TRUE(contains(unknown.err, "t_vv")) << unknown.err;
  EXPECT_FALSE(fs::exists(sb.path("u")));
  const auto outside = sb.run(base + sb.path("o").string() + " --params " + sb.write("o.csv", with_parameter(csv, "t_v", "50")));
  EXPECT_EQ(outside.code, 2);
  EXPECT_TRUE(contains(outside.err, "o.csv:2: t_v:")) << outside.err;
  EXPECT_TRUE(contains(outside.err, "bounds")) << outside.err;
  EXPECT_FALSE(fs::exists(sb.path("o")));
}

TEST(Cli, RunSeedIsValidatedLikeTheScenarioKey) {
  Sandbox sb;
  for (const std::string bad : {"-1", "99999999999999999999", "x"}) {
    const auto r = sb.run("run " + src + "/scenarios/mav_baseline.yaml --quiet --seed " + bad + " --out " +
                          sb.path("s").string());
    EXPECT_EQ(r.code, 2) << bad;
    EXPECT_TRUE(contains(r.err, "--seed " + bad + ": optimiser.seed:")) << r.err;
    EXPECT_FALSE(fs::exists(sb.path("s")));
  }
  const auto ok = sb.run("run " + src + "/scenarios/mav_baseline.yaml --quiet --seed 7 --set optimiser.seed=3 "
                         "--set optimiser.hops=2 --out " + sb.path("s").string());
  ASSERT_EQ(ok.code, 0) << ok.err;
  EXPECT_EQ(summary_of(sb.path("s"))["seed"], "7");  // --seed wins over --set
}

TEST(Cli, UnusableOutIsInvalidInputBeforeAnyWork) {
  // --out naming a file (or a folder under one): exit 2 at once, the file untouched.
  Sandbox sb;
  const std::string file = sb.write("afile", "keep me");
  for (const std::string cmd : {"run", "propagate", "bench"}) {
    for (const std::string& out : {file, file + "/sub"}) {
      const auto r = sb.run(cmd + " " + src + "/scenarios/mav_baseline.yaml --quiet --out " + out);
      EXPECT_EQ(r.code, 2) << cmd << " " << out;
      EXPECT_TRUE(contains(r.err, "--out " + out + ": ")) << r.err;
      EXPECT_TRUE(contains(r.err, "not a directory")) << r.err;
    }
  }
  EXPECT_EQ(Sandbox::slurp(file), "keep me");
}

TEST(Cli, AResultSetReplacesTheOptionalFilesOfAnEarlierOne) {
  // run writes mbh_log.csv, output.steps adds steps.csv; a later propagate into the same folder
  // leaves neither behind (summary.csv would no longer describe them).
  Sandbox sb;
  const std::string out = sb.path("r").string();
  ASSERT_EQ(sb.run("run " + src + "/scenarios/mav_baseline.yaml --quiet --set optimiser.hops=2 --set output.steps=true "
                   "--out " + out).code, 0);
  ASSERT_TRUE(fs::exists(sb.path("r") / "mbh_log.csv"));
  ASSERT_TRUE(fs::exists(sb.path("r") / "steps.csv"));
  ASSERT_EQ(sb.run("propagate " + src + "/scenarios/mav_baseline.yaml --quiet --out " + out).code, 0);
  EXPECT_FALSE(fs::exists(sb.path("r") / "mbh_log.csv"));
  EXPECT_FALSE(fs::exists(sb.path("r") / "steps.csv"));
  EXPECT_EQ(summary_of(sb.path("r"))["command"], "propagate");
}

TEST(Cli, FallingBodyReproducesSeedTable81) {
  Sandbox sb;
  const fs::path out = sb.path("fb");
  for (const char* method : {"rk4", "rkf45", "rkf78", "dopri87", "tsi"}) {
    const auto r = sb.run("propagate " + src + "/scenarios/verification/falling_body.yaml --quiet --out " +
                          out.string() + " --set integrator.method=" + method);
    ASSERT_EQ(r.code, 0) << method << ": " << r.err;
    const auto traj = trajopt::output::parse_csv(Sandbox::slurp(out / "trajectory.csv"));
    // seed-000 Table 8.1: v = −9.81, −49.05, −147.15, −245.25 m/s at 1, 5, 15, 25 s.
    const std::vector<std::pair<double, double>> table{{1, -9.81}, {5, -49.05}, {15, -147.15}, {25, -245.25}};
    for (const auto& [t, v] : table) {
      bool found = false;
      for (const auto& row : traj.rows)
        if (std::stod(row[0]) == t) {
          EXPECT_NEAR(std::stod(row[6]), v, 1e-9) << method << " at t = " << t;
          found = true;
          break;
        }
      EXPECT_TRUE(found) << method << ": no row at t = " << t;
    }
  }
}

TEST(Cli, OutputTimesAreSampledBesideTheGrid) {
  // output.times_s (1, 5, 15, 25 s in falling_body.yaml) gives trajectory rows at exactly those
  // instants, without grid instants or between those of another step, each once, in time order.
  const std::string src = TRAJOPT_SOURCE_DIR;
  Sandbox sb;
  const fs::path out = sb.path("fb_times");
  for (const char* grid : {"100", "7"}) {  // 100 s: no grid instant before the end (25 s)
    const auto r = sb.run("propagate " + src + "/scenarios/verification/falling_body.yaml --quiet --out " + out.string() +
                          " --set output.sample_step_s=" + grid + " --set integrator.method=rkf78");
    ASSERT_EQ(r.code, 0) << r.err;
    const auto traj = trajopt::output::parse_csv(Sandbox::slurp(out / "trajectory.csv"));
    std::vector<double> t;
    for (const auto& row : traj.rows) t.push_back(std::stod(row[0]));
    for (std::size_t i = 1; i < t.size(); ++i) EXPECT_LT(t[i - 1], t[i]) << "grid " << grid;
    std::vector<double> expected{0, 1, 5, 15, 25};
    if (std::string(grid) == "7") expected = {0, 1, 5, 7, 14, 15, 21, 25};
    EXPECT_EQ(t, expected) << "grid " << grid;
    // seed-000 Table 8.1 velocities at the requested instants
    const std::vector<std::pair<double, double>> table{{1, -9.81}, {5, -49.05}, {15, -147.15}, {25, -245.25}};
    for (const auto& [tt, v] : table)
      for (const auto& row : traj.rows)
        if (std::stod(row[0]) == tt) {
          EXPECT_NEAR(std::stod(row[6]), v, 1e-9) << "grid " << grid << " t = " << tt;
        }
  }
}

TEST(Cli, BurnThrottleScalesThrustAndMassFlow) {
  // V1 with burns.1.throttle = 0.5: the mass falls at half the rate (m = m0 − 0.5·T·t/(g0·Isp),
  // the rocket equation for a constant thrust) and the run equals, bit for bit, one with a stage
  // of half the thrust (0.5·5300 N = 2650 N exactly), for an RK method and for TSI.
  const std::string src = TRAJOPT_SOURCE_DIR;
  Sandbox sb;
  for (const char* method : {"rkf78", "tsi"}) {
    const std::string base = "propagate " + src + "/scenarios/verification/mav_open_loop.yaml --quiet --set integrator.method=" +
                             method + " --out ";
    const auto a = sb.run(base + sb.path("thr_a").string() + " --set burns.1.throttle=0.5");
    ASSERT_EQ(a.code, 0) << a.err;
    const auto b = sb.run(base + sb.path("thr_b").string() + " --set vehicle.stages.1.thrust_n=2650");
    ASSERT_EQ(b.code, 0) << b.err;
    const std::string fa = Sandbox::slurp(sb.path("thr_a") / "final_state.csv");
    EXPECT_EQ(fa, Sandbox::slurp(sb.path("thr_b") / "final_state.csv")) << method;
    const auto f = trajopt::output::parse_csv(fa);
    ASSERT_EQ(f.rows.size(), 1u);
    const double g0 = 9.80665, expected = 227.0 - 0.5 * 5300.0 * 60.0 / (g0 * 328.6);
    EXPECT_NEAR(std::stod(f.rows[0][7]), expected, 1e-9) << method;  // mass_kg
    // thrust_n during the burn (the final row is at burnout, 60 s, with the engine off)
    const auto tr = trajopt::output::parse_csv(Sandbox::slurp(sb.path("thr_a") / "trajectory.csv"));
    int checked = 0;
    for (const auto& row : tr.rows)
      if (std::stod(row[0]) == 45.0) {
        EXPECT_NEAR(std::stod(row[17]), 2650.0, 1e-9) << method;
        ++checked;
      }
    EXPECT_EQ(checked, 1) << method;
  }
  // out of (0, 1]: exit 2 naming the key
  const auto bad = sb.run("propagate " + src + "/scenarios/verification/mav_open_loop.yaml --quiet --out " +
                          sb.path("thr_bad").string() + " --set burns.1.throttle=1.5");
  EXPECT_EQ(bad.code, 2);
  EXPECT_TRUE(contains(bad.err, "burns.1.throttle")) << bad.err;
}

TEST(Cli, ExplicitBurnEndsWhenThePropellantIsUsedUp) {
  // V1 (5300 N, Isp 328.6 s for 60 s: 98.9 kg) with 50 kg loaded: the burn ends when it is gone,
  // at t = 50 g0 Isp / T (closed form), a burnout event says why, the mass ends at m0 − 50 kg.
  const std::string src = TRAJOPT_SOURCE_DIR;
  const std::string v1 = src + "/scenarios/verification/mav_open_loop.yaml";
  Sandbox sb;
  const double g0 = 9.80665, t_dry = 50.0 * g0 * 328.6 / 5300.0;
  for (const char* method : {"rkf78", "tsi"}) {
    const fs::path out = sb.path(std::string("dry_") + method);
    const auto r = sb.run("propagate " + v1 + " --quiet --out " + out.string() + " --set integrator.method=" + method +
                          " --set vehicle.stages.1.propellant_kg=50");
    ASSERT_EQ(r.code, 0) << r.err;
    bool burnout = false;
    for (const auto& row : trajopt::output::parse_csv(Sandbox::slurp(out / "events.csv")).rows)
      if (contains(row[1], "burnout")) {
        burnout = true;
        EXPECT_NEAR(std::stod(row[0]), t_dry, 1e-9) << method;
        EXPECT_TRUE(contains(row[2], "propellant exhausted")) << row[2];
      }
    EXPECT_TRUE(burnout) << method;
    double min_mass = 1e300;
    for (const auto& row : trajopt::output::parse_csv(Sandbox::slurp(out / "trajectory.csv")).rows)
      min_mass = std::min(min_mass, std::stod(row[7]));
    EXPECT_NEAR(min_mass, 227.0 - 50.0, 1e-9) << method;
  }
  // No propellant_kg and an initial mass that cannot hold what the burns use: invalid input.
  const fs::path bad = sb.path("dry_bad");
  const auto r = sb.run("propagate " + v1 + " --quiet --out " + bad.string() + " --set vehicle.initial_mass_kg=50");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "vehicle.initial_mass_kg")) << r.err;
  EXPECT_FALSE(fs::exists(bad));
}

TEST(Cli, NumericalTroubleIsANumericalFailure) {
  Sandbox sb;
  // A low-thrust state at 1e308 m: |r|^3 does not exist in double (altitude inf, inclination
  // NaN): invalid input, naming the key.
  const fs::path far = sb.path("far");
  auto r = sb.run("propagate " + src + "/scenarios/verification/lowthrust_no_gravity.yaml --quiet --out " + far.string() +
                  " --set 'propagation.lowthrust.initial_state.position_m=[0, -1e308, 0]'");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "propagation.lowthrust.initial_state.position_m")) << r.err;
  EXPECT_FALSE(fs::exists(far));
  // A falling body thrown at 1e308 m/s overflows: exit 1, status numerical_failure, files written.
  const fs::path inf = sb.path("inf");
  r = sb.run("propagate " + src + "/scenarios/verification/falling_body.yaml --quiet --out " + inf.string() +
             " --set propagation.falling_body.initial_velocity_mps=1e308");
  EXPECT_EQ(r.code, 1) << r.err;
  const auto kv = summary_of(inf);
  EXPECT_EQ(kv.at("status"), "numerical_failure");
  EXPECT_EQ(kv.at("propagation_status"), "non_finite");
}

TEST(Cli, TsiKernelsAreCompiledBeforeTheClock) {
  // A cold kernel cache: propagate compiles the kernels first, says so, and reports the time in
  // summary.csv; none is compiled inside the timed propagation. A warm cache compiles nothing.
  Sandbox sb;
  ::setenv("TRAJOPT_KERNEL_CACHE", sb.path("kernels").c_str(), 1);
  const std::string base = "propagate " + src + "/scenarios/verification/kepler.yaml --set integrator.method=tsi "
                           "--set integrator.order=15 --set integrator.tsi_compile=true --out ";
  const auto cold = sb.run(base + sb.path("cold").string());
  const auto warm = sb.run(base + sb.path("warm").string());
  ::unsetenv("TRAJOPT_KERNEL_CACHE");
  ASSERT_EQ(cold.code, 0) << cold.err;
  ASSERT_EQ(warm.code, 0) << warm.err;
  EXPECT_TRUE(contains(cold.err, "compiled 1 TSI kernels in")) << cold.err;
  EXPECT_TRUE(contains(cold.err, "before the clock starts")) << cold.err;
  const auto c = summary_of(sb.path("cold")), w = summary_of(sb.path("warm"));
  EXPECT_EQ(c.at("tsi_kernels_compiled"), "1");
  EXPECT_GT(std::stod(c.at("tsi_compile_s")), 0.0);
  EXPECT_EQ(std::stod(c.at("tsi_compile_in_clock_s")), 0.0);
  EXPECT_EQ(w.at("tsi_kernels_compiled"), "0");
  EXPECT_FALSE(contains(warm.err, "compiled")) << warm.err;
  EXPECT_EQ(Sandbox::slurp(sb.path("cold") / "final_state.csv"), Sandbox::slurp(sb.path("warm") / "final_state.csv"));
}

TEST(Cli, TsiStepCheckIsAScenarioKey) {
  // integrator.tsi_step_check = defect reaches the stepper and summary.csv; on V2 at order 20 the
  // a-priori steps all pass the check (0 rejected), so the result is the unchecked one bit for
  // bit, at one double RHS call more per step.
  Sandbox sb;
  const std::string base = "propagate " + src + "/scenarios/verification/mav_two_stage_gravity_turn.yaml --quiet "
                           "--set integrator.method=tsi --set integrator.order=20 --out ";
  const auto a = sb.run(base + sb.path("chk_none").string());
  ASSERT_EQ(a.code, 0) << a.err;
  const auto b = sb.run(base + sb.path("chk_defect").string() + " --set integrator.tsi_step_check=defect");
  ASSERT_EQ(b.code, 0) << b.err;
  const auto sum = trajopt::output::parse_csv(Sandbox::slurp(sb.path("chk_defect") / "summary.csv"));
  auto value = [&](const std::string& key) {
    for (const auto& row : sum.rows)
      if (row.size() == 2 && row[0] == key) return row[1];
    return std::string("(missing)");
  };
  EXPECT_EQ(value("tsi_step_check"), "defect");
  EXPECT_EQ(value("rejected_steps"), "0");
  EXPECT_EQ(Sandbox::slurp(sb.path("chk_none") / "final_state.csv"), Sandbox::slurp(sb.path("chk_defect") / "final_state.csv"));
  const auto bad = sb.run(base + sb.path("chk_bad").string() + " --set integrator.tsi_step_check=maybe");
  EXPECT_EQ(bad.code, 2);
  EXPECT_TRUE(contains(bad.err, "integrator.tsi_step_check")) << bad.err;
  EXPECT_FALSE(fs::exists(sb.path("chk_bad")));
}

TEST(Cli, StepsCsvListsEveryStep) {
  // output.steps = true adds steps.csv and changes nothing else; its rows are the integrator's
  // steps (as many as summary.csv counts), tiling [0, 600 s] and starting at every event of
  // events.csv; a fixed-step RK4 takes its step_s wherever nothing else ends the step.
  Sandbox sb;
  const std::string v2 = "propagate " + src + "/scenarios/verification/mav_two_stage_gravity_turn.yaml --quiet --out ";
  for (const std::string method : {"tsi", "rkf78", "rk4"}) {
    SCOPED_TRACE(method);
    const std::string base = v2 + sb.path(method).string() + " --set integrator.method=" + method +
                             (method == "rk4" ? " --set integrator.step_s=2" : " --set integrator.tolerance=1e-10");
    const auto plain = sb.run(base);
    ASSERT_EQ(plain.code, 0) << plain.err;
    EXPECT_FALSE(fs::exists(sb.path(method) / "steps.csv"));
    const std::string final_plain = Sandbox::slurp(sb.path(method) / "final_state.csv");
    const auto with = sb.run(base + " --set output.steps=true");
    ASSERT_EQ(with.code, 0) << with.err;
    const fs::path dir = sb.path(method);
    EXPECT_EQ(Sandbox::slurp(dir / "final_state.csv"), final_plain);
    const auto steps = trajopt::output::parse_csv(Sandbox::slurp(dir / "steps.csv"));
    std::vector<double> events;
    for (const auto& row : trajopt::output::parse_csv(Sandbox::slurp(dir / "events.csv")).rows) events.push_back(std::stod(row[0]));
    ASSERT_GE(events.size(), 13u);
    trajopt::testing::expect_steps_tile_the_run(steps, 0.0, 600.0, events);
    EXPECT_EQ(steps.rows.back()[5], "end");
    EXPECT_EQ(steps.rows.front()[6], "vertical_rise");
    EXPECT_EQ(steps.rows.back()[6], "gravity_turn");
    std::string counted = "(missing)";
    for (const auto& row : trajopt::output::parse_csv(Sandbox::slurp(dir / "summary.csv")).rows)
      if (row.size() == 2 && row[0] == "steps") counted = row[1];
    EXPECT_EQ(counted, std::to_string(steps.rows.size()));
    if (method == "rk4") {
      int full = 0;
      for (const auto& r : steps.rows)
        if (r[5] == "control") {
          EXPECT_NEAR(std::stod(r[3]), 2.0, 1e-13);  // 2 s as the clock can step it: fl(t + 2) − t
          ++full;
        }
      EXPECT_GT(full, 250);  // 600 s in 2 s steps, less those cut by the 14 events
    }
  }
  const auto bad = sb.run(v2 + sb.path("bad").string() + " --set output.steps=maybe");
  EXPECT_EQ(bad.code, 2);
  EXPECT_TRUE(contains(bad.err, "output.steps")) << bad.err;
  EXPECT_FALSE(fs::exists(sb.path("bad")));
}

TEST(Cli, TsiCompileGivesTheInterpretersResults) {
  // integrator.tsi_compile = true: the kernels are compiled into TRAJOPT_KERNEL_CACHE and the
  // result files are the interpreter's, byte for byte.
  Sandbox sb;
  ::setenv("TRAJOPT_KERNEL_CACHE", sb.path("kernels").c_str(), 1);
  const std::string base = "propagate " + src + "/scenarios/verification/kepler.yaml --quiet --set integrator.method=tsi "
                           "--set integrator.order=15 --out ";
  const auto a = sb.run(base + sb.path("interp").string());
  const auto b = sb.run(base + sb.path("compiled").string() + " --set integrator.tsi_compile=true");
  ::unsetenv("TRAJOPT_KERNEL_CACHE");
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_EQ(b.err, "");  // no fall-back warning: the kernel was compiled and used
  EXPECT_FALSE(fs::is_empty(sb.path("kernels")));
  for (const char* f : {"final_state.csv", "trajectory.csv", "events.csv"})
    EXPECT_EQ(Sandbox::slurp(sb.path("interp") / f), Sandbox::slurp(sb.path("compiled") / f)) << f;
  EXPECT_TRUE(contains(Sandbox::slurp(sb.path("compiled") / "summary.csv"), "tsi_compile,true")) << "summary";
}

TEST(Cli, DiffExitCodes) {
  Sandbox sb;
  const std::string a = sb.write("a.csv", "t_s,x_m\n0,1\n1,2\n");
  const std::string b = sb.write("b.csv", "t_s,x_m\n0,1\n1,2.0000001\n");
  EXPECT_EQ(sb.run("diff " + a + " " + a).code, 0);
  auto r = sb.run("diff " + a + " " + b + " --rtol 1e-9");
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(contains(r.out, "row 2 (t_s=1), column x_m: expected 2, actual 2.0000001")) << r.out;
  EXPECT_EQ(sb.run("diff " + a + " " + b + " --rtol 1e-6").code, 0);
  EXPECT_EQ(sb.run("diff " + a + " " + sb.path("missing.csv").string()).code, 2);
  // Two empty files do not "agree"; a binary file is not a CSV: invalid input, exit 2.
  const std::string empty = sb.write("empty.csv", "");
  r = sb.run("diff " + empty + " " + empty);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "empty.csv: empty file")) << r.err;
  const std::string binary = sb.write("bin.csv", std::string("t_s,x_m\n0,\0\x7f\n", 11));
  r = sb.run("diff " + a + " " + binary);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "bin.csv: not a text CSV file")) << r.err;
}

}  // namespace
