// The real binary, as users and scripts drive it: exit codes, messages on stderr that
// name file, line and key, nothing written on invalid input, stdout/stderr discipline, the
// result files and their columns, and the falling-body check of Petrovic-T Table 8.1
// read back from trajectory.csv.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include "output/csv.hpp"
#include "output/result_tables.hpp"
#include "support/sandbox.hpp"
#include "support/slurp.hpp"
#include "support/steps_csv.hpp"

namespace fs = std::filesystem;

namespace {

const std::string src = TRAJOPT_SOURCE_DIR;

using Run = trajopt::testing::CommandResult;
using trajopt::testing::Sandbox;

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
  // Progress for anything longer than a second, at most one line per second; a
  // two-hop run prints only its closing lines.
  Sandbox sb;
  const auto r = sb.run("run " + src + "/scenarios/mav_baseline.yaml --set optimiser.hops=2 --out " + sb.path("r").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(contains(r.err, "MBH hop ")) << r.err;
  EXPECT_TRUE(contains(r.err, "run mav_baseline: feasible")) << r.err;
}

TEST(Cli, LongPropagationsShowProgress) {
  // Progress on stderr for anything longer than a second. Kepler over 100 periods with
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
  // Exit 1 when the run finished but failed, files still written. An ascent that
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

// The entries of a folder (names only).
std::set<std::string> entries(const fs::path& dir) {
  std::set<std::string> s;
  for (const auto& e : fs::directory_iterator(dir)) s.insert(e.path().filename().string());
  return s;
}

TEST(Cli, EachCommandHasItsOwnDefaultFolder) {
  // Without --out, run writes results/<name>/, propagate results/<name>.propagate/ and bench
  // results/<name>.bench/: a propagate or bench after a run leaves the run's result set whole.
  Sandbox sb;
  const std::string cd = "cd " + sb.path("").string() + " && " + std::string(TRAJOPT_EXE) + " ";
  const std::string baseline = src + "/scenarios/mav_baseline.yaml --quiet";
  for (const std::string& args : {"run " + baseline + " --set optimiser.hops=2", "propagate " + baseline,
                                 "bench " + baseline + " --integrators rkf45 --tolerances 1e-6 --repeat 1"})
    ASSERT_EQ(std::system((cd + args + " > /dev/null 2>&1").c_str()), 0) << args;
  const fs::path results = sb.path("results");
  EXPECT_EQ(entries(results), (std::set<std::string>{"mav_baseline", "mav_baseline.propagate", "mav_baseline.bench"}));
  EXPECT_EQ(summary_of(results / "mav_baseline")["command"], "run");
  EXPECT_TRUE(fs::exists(results / "mav_baseline" / "mbh_log.csv"));
  EXPECT_EQ(summary_of(results / "mav_baseline.propagate")["command"], "propagate");
  EXPECT_EQ(summary_of(results / "mav_baseline.bench")["command"], "bench");
  EXPECT_TRUE(fs::exists(results / "mav_baseline.bench" / "cpu_times.csv"));
}

// The inclination [deg] of the orbit through the state of a trajectory row.
double inclination_of_row(const std::vector<std::string>& row) {
  const double x = std::stod(row[1]), y = std::stod(row[2]), z = std::stod(row[3]);
  const double vx = std::stod(row[4]), vy = std::stod(row[5]), vz = std::stod(row[6]);
  const double hx = y * vz - z * vy, hy = z * vx - x * vz, hz = x * vy - y * vx;
  return std::acos(hz / std::sqrt(hx * hx + hy * hy + hz * hz)) * 180.0 / M_PI;
}

// Every file of a Kepler result folder describes the same propagation: trajectory.csv ends in
// final_state.csv's row, whose orbit has summary.csv's inclination; returns that inclination.
double consistent_kepler_inclination(const fs::path& dir) {
  const auto traj = trajopt::output::parse_csv(Sandbox::slurp(dir / "trajectory.csv"));
  const auto fin = trajopt::output::parse_csv(Sandbox::slurp(dir / "final_state.csv"));
  EXPECT_FALSE(traj.rows.empty());
  EXPECT_EQ(fin.rows.size(), 1u);
  if (traj.rows.empty() || fin.rows.size() != 1) return NAN;
  EXPECT_EQ(traj.rows.back(), fin.rows[0]) << "trajectory.csv and final_state.csv come from different runs";
  const double i = std::stod(summary_of(dir)["final_inclination_deg"]);
  EXPECT_NEAR(inclination_of_row(fin.rows[0]), i, 1e-6) << "final_state.csv and summary.csv come from different runs";
  return i;
}

TEST(Cli, TwoRunsIntoOneFolderAtOnceLeaveOneCompleteSet) {
  // Two propagations of different orbits (45° and 46°) written into the same --out at the same
  // time: the folder holds the files of one of them, all of them.
  Sandbox sb;
  const fs::path out = sb.path("shared");
  const std::string base = std::string(TRAJOPT_EXE) + " propagate " + src +
                           "/scenarios/verification/kepler.yaml --quiet --set output.sample_step_s=0.5 --out " +
                           out.string() + " --set propagation.kepler.inclination_deg=";
  for (int round = 0; round < 4; ++round) {
    const std::string both = "(" + base + "45 & " + base + "46 & wait) > /dev/null 2>&1";
    ASSERT_EQ(std::system(both.c_str()), 0);
    const double i = consistent_kepler_inclination(out);
    EXPECT_TRUE(std::fabs(i - 45) < 1e-6 || std::fabs(i - 46) < 1e-6) << i;
    EXPECT_EQ(entries(sb.path("")).count("shared"), 1u);
    for (const auto& name : entries(sb.path(""))) EXPECT_EQ(name.find(".shared."), std::string::npos) << name << " left";
  }
}

TEST(Cli, TemporariesOfAKilledWriterAreRemoved) {
  // What a writer killed by SIGKILL leaves (its staging folder beside --out, or a partial file of
  // an older version inside it) is removed by the next result set written there.
  Sandbox sb;
  const pid_t dead = ::fork();
  if (dead == 0) ::_exit(0);
  ::waitpid(dead, nullptr, 0);
  const fs::path out = sb.path("k");
  fs::create_directories(out);
  sb.write("k/trajectory.csv.tmp-" + std::to_string(dead), "t_s,x_m\r\n0,");
  const std::string staging = ".k.tmp-" + std::to_string(dead) + "-0";
  fs::create_directories(sb.path(staging));
  sb.write(staging + "/trajectory.csv", "t_s,x_m\r\n0,");
  const auto r = sb.run("propagate " + src + "/scenarios/verification/kepler.yaml --quiet --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(fs::exists(sb.path(staging)));
  for (const auto& name : entries(out)) EXPECT_EQ(name.find(".tmp-"), std::string::npos) << name << " left";
}

TEST(Cli, AFolderThatIsNotAResultFolderIsNeverReplaced) {
  // A result set replaces its whole folder, so --out must be new, empty or an earlier result
  // set: a folder with other files, or the current folder, is invalid input (exit 2, untouched).
  Sandbox sb;
  const std::string notes = sb.write("notes.txt", "keep me");
  const std::string kepler = "propagate " + src + "/scenarios/verification/kepler.yaml --quiet --out ";
  auto r = sb.run(kepler + sb.path("").string());
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "not a trajopt result file")) << r.err;
  EXPECT_EQ(Sandbox::slurp(notes), "keep me");
  fs::create_directories(sb.path("here"));
  const std::string cd = "cd " + sb.path("here").string() + " && " + std::string(TRAJOPT_EXE) + " " + kepler + ". 2> " +
                         sb.path("err.txt").string();
  const int rc = std::system(cd.c_str());
  EXPECT_EQ(WEXITSTATUS(rc), 2);
  EXPECT_TRUE(contains(Sandbox::slurp(sb.path("err.txt")), "current folder")) << Sandbox::slurp(sb.path("err.txt"));
  EXPECT_TRUE(fs::is_empty(sb.path("here")));
}

TEST(Cli, OutWhereNoFolderCanBeCreatedIsInvalidInput) {
  // /proc takes no new folders, even for root: exit 2 before any work, as for any unusable --out.
  Sandbox sb;
  for (const std::string cmd : {"run", "propagate", "bench"}) {
    const auto r = sb.run(cmd + " " + src + "/scenarios/mav_baseline.yaml --quiet --out /proc/trajopt_nope");
    EXPECT_EQ(r.code, 2) << cmd << ": " << r.err;
    EXPECT_TRUE(contains(r.err, "--out /proc/trajopt_nope: cannot create folders in /proc")) << r.err;
  }
}

TEST(Cli, ResultsThatCannotBeWrittenExitThreeAndKeepTheEarlierSet) {
  // A write that fails (here: a file-size limit, EFBIG, as a full disk gives ENOSPC) is exit 3,
  // "results not written" on stderr, and the folder keeps the earlier result set, complete —
  // also when the failing file (steps.csv, the only large one) comes after others were done.
  Sandbox sb;
  const fs::path out = sb.path("full");
  const std::string args = "propagate " + src + "/scenarios/verification/kepler.yaml --quiet --out " + out.string() +
                           " --set integrator.method=rk4 --set integrator.step_s=1 --set output.sample_step_s=1000"
                           " --set propagation.kepler.inclination_deg=";
  ASSERT_EQ(sb.run(args + "45").code, 0);
  const std::string limited = "trap '' XFSZ; ulimit -f 64; " + std::string(TRAJOPT_EXE) + " " + args +
                              "46 --set output.steps=true 2> " + sb.path("err.txt").string();
  const int rc = std::system(limited.c_str());
  ASSERT_TRUE(WIFEXITED(rc));
  EXPECT_EQ(WEXITSTATUS(rc), 3);
  const std::string err = Sandbox::slurp(sb.path("err.txt"));
  EXPECT_TRUE(contains(err, "trajopt propagate: results not written: cannot write ")) << err;
  EXPECT_TRUE(contains(err, "steps.csv: File too large")) << err;
  EXPECT_NEAR(consistent_kepler_inclination(out), 45.0, 1e-6);
  for (const auto& name : entries(sb.path(""))) EXPECT_EQ(name.find(".full."), std::string::npos) << name << " left";
}

TEST(Cli, AResultFolderSaysHowToReproduceIt) {
  // scenario.yaml is the resolved scenario exactly as `check` prints it, and propagating it
  // again gives the same result; summary.csv names the version, the commit and the thread count
  // actually used.
  Sandbox sb;
  const std::string kepler = src + "/scenarios/verification/kepler.yaml --set integrator.tolerance=1e-11";
  const auto checked = sb.run("check " + kepler);
  ASSERT_EQ(checked.code, 0) << checked.err;
  ASSERT_EQ(sb.run("propagate " + kepler + " --quiet --out " + sb.path("a").string()).code, 0);
  EXPECT_EQ(Sandbox::slurp(sb.path("a") / "scenario.yaml"), checked.out);
  ASSERT_EQ(sb.run("propagate " + sb.path("a").string() + "/scenario.yaml --quiet --out " + sb.path("b").string()).code, 0);
  EXPECT_EQ(Sandbox::slurp(sb.path("a") / "final_state.csv"), Sandbox::slurp(sb.path("b") / "final_state.csv"));
  auto kv = summary_of(sb.path("a"));
  const std::string version = sb.run("--version").out;  // "trajopt X.Y.Z\n"
  EXPECT_EQ("trajopt " + kv["trajopt_version"] + "\n", version);
  EXPECT_EQ(kv["threads"], "1");
  EXPECT_TRUE(contains(kv["command_line"], "propagate ")) << kv["command_line"];
  EXPECT_TRUE(contains(kv["command_line"], "--set integrator.tolerance=1e-11")) << kv["command_line"];
  // The commit: a commit of this repository (its hash, "-dirty" with local changes), or
  // "unknown" when the binary was not built from a git checkout.
  const std::string commit = kv["trajopt_commit"];
  if (commit != "unknown") {
    const std::string hash = commit.substr(0, commit.find('-'));
    EXPECT_EQ(hash.size(), 40u) << commit;
    EXPECT_TRUE(commit.size() == 40 || commit.substr(40) == "-dirty") << commit;
    EXPECT_EQ(std::system(("git -C " + src + " cat-file -e " + hash + "^{commit} 2>/dev/null").c_str()), 0) << commit;
  }
  // run: the worker threads used (one per chain at most), not the --threads option's 0.
  const std::string run = "run " + src + "/scenarios/mav_baseline.yaml --quiet --set optimiser.hops=2 --set optimiser.chains=2 ";
  ASSERT_EQ(sb.run(run + "--out " + sb.path("r0").string()).code, 0);
  ASSERT_EQ(sb.run(run + "--threads 1 --out " + sb.path("r1").string()).code, 0);
  const long hw = std::max(1L, ::sysconf(_SC_NPROCESSORS_ONLN));
  kv = summary_of(sb.path("r0"));
  EXPECT_EQ(kv["threads"], std::to_string(std::min(hw, 2L)));
  EXPECT_EQ(kv["threads_requested"], "0");
  EXPECT_EQ(summary_of(sb.path("r1"))["threads"], "1");
  EXPECT_TRUE(fs::exists(sb.path("r0") / "scenario.yaml"));
  ASSERT_EQ(sb.run("bench " + src + "/scenarios/verification/kepler.yaml --quiet --integrators rkf45 --tolerances 1e-6 "
                   "--repeat 1 --out " + sb.path("bench").string()).code, 0);
  EXPECT_EQ(summary_of(sb.path("bench"))["threads"], "1");
  EXPECT_TRUE(fs::exists(sb.path("bench") / "scenario.yaml"));
}

TEST(Cli, AnInfeasibleResultNamesEachConstraint) {
  // The nominal baseline ascent misses the 460 km target periapsis: summary.csv gives every
  // constraint with value, relation, target, tolerance and unit, and stderr lists the unmet ones.
  Sandbox sb;
  const fs::path out = sb.path("nominal");
  const auto r = sb.run("propagate " + src + "/scenarios/mav_baseline.yaml --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  auto kv = summary_of(out);
  ASSERT_EQ(kv["feasible"], "false");
  const std::string apo = "constraint.coast_apoapsis_altitude.";
  EXPECT_DOUBLE_EQ(std::stod(kv[apo + "value"]), std::stod(kv["coast_apoapsis_altitude_m"]) / 1000.0);
  EXPECT_NEAR(std::stod(kv[apo + "target"]), 460.0, 1e-9);  // target.periapsis_altitude_m, in km
  EXPECT_EQ(kv[apo + "relation"], "=");
  EXPECT_EQ(kv[apo + "unit"], "km");
  EXPECT_EQ(kv[apo + "tolerance"], kv["constraint_tolerance"]);  // 1e-3 of the 1 km unit
  EXPECT_EQ(kv[apo + "status"], "violated");
  EXPECT_NEAR(std::stod(kv[apo + "violation"]), std::fabs(std::stod(kv[apo + "value"]) - 460.0), 1e-9);
  const std::string inc = "constraint.inclination_max.";
  EXPECT_EQ(kv[inc + "value"], kv["final_inclination_deg"]);
  EXPECT_NEAR(std::stod(kv[inc + "target"]), 45.2, 1e-12);
  EXPECT_EQ(kv[inc + "relation"], "<=");
  EXPECT_EQ(kv[inc + "unit"], "deg");
  EXPECT_NEAR(std::stod(kv["constraint.inclination_min.target"]), 44.8, 1e-12);
  EXPECT_EQ(kv["constraint.inclination_min.relation"], ">=");
  EXPECT_EQ(kv["constraint.launch_angle.target"], "35");
  EXPECT_EQ(kv["constraint.insertion_propellant.unit"], "kg");
  // The largest violation, each in units of its own tolerance, is the unitless constraint_violation.
  double worst = 0;
  int records = 0;
  for (const auto& [k, v] : kv)
    if (k.rfind("constraint.", 0) == 0 && k.size() > 10 && k.substr(k.size() - 10) == ".violation") {
      const std::string name = k.substr(0, k.size() - 10);
      worst = std::max(worst, std::stod(v) * std::stod(kv["constraint_tolerance"]) / std::stod(kv[name + ".tolerance"]));
      ++records;
    }
  EXPECT_EQ(records, 6);
  EXPECT_NEAR(worst, std::stod(kv["constraint_violation"]), 1e-9 * worst);
  EXPECT_TRUE(contains(r.err, "propagate mav_baseline: constraints not met:\n  coast_apoapsis_altitude: ")) << r.err;
  EXPECT_TRUE(contains(r.err, " km, needs = 460 km within 0.001 km (off by ")) << r.err;
  EXPECT_FALSE(contains(r.err, "  launch_angle:")) << "only the unmet ones: " << r.err;
}

TEST(Cli, FallingBodyReproducesSeedTable81) {
  Sandbox sb;
  const fs::path out = sb.path("fb");
  for (const char* method : {"rk4", "rkf45", "rkf78", "dopri87", "tsi"}) {
    const auto r = sb.run("propagate " + src + "/scenarios/verification/falling_body.yaml --quiet --out " +
                          out.string() + " --set integrator.method=" + method);
    ASSERT_EQ(r.code, 0) << method << ": " << r.err;
    const auto traj = trajopt::output::parse_csv(Sandbox::slurp(out / "trajectory.csv"));
    // Petrovic-T Table 8.1: v = −9.81, −49.05, −147.15, −245.25 m/s at 1, 5, 15, 25 s.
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
    // Petrovic-T Table 8.1 velocities at the requested instants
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
