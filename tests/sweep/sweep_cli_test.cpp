// `trajopt sweep` as users drive it: cases.csv against direct runs of the same cases, resume
// (only the missing cases run; a changed base scenario runs all again), SIGINT, failing cases
// (exit 1, timeout), bad sweep files (exit 2, nothing written), the Slurm array script run task
// by task, and (MPI builds) mpirun -np 2 against one process.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <thread>

#include "output/csv.hpp"
#include "support/sandbox.hpp"
#include "support/slurp.hpp"

namespace fs = std::filesystem;
using trajopt::testing::slurp;

namespace {

const std::string src = TRAJOPT_SOURCE_DIR;
const std::string exe = TRAJOPT_EXE;
const std::string small = src + "/scenarios/sweeps/small_latitude_azimuth.yaml";

using Result = trajopt::testing::CommandResult;
using trajopt::testing::Sandbox;

bool contains(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }

trajopt::output::CsvDocument csv(const fs::path& p) { return trajopt::output::parse_csv(slurp(p)); }

std::map<std::string, std::string> summary_of(const fs::path& dir) {
  std::map<std::string, std::string> kv;
  for (const auto& row : csv(dir / "summary.csv").rows) kv[row[0]] = row[1];
  return kv;
}

std::size_t column(const trajopt::output::CsvDocument& d, const std::string& name) {
  for (std::size_t i = 0; i < d.header.size(); ++i)
    if (d.header[i] == name) return i;
  ADD_FAILURE() << "no column " << name;
  return 0;
}

std::size_t records_in(const fs::path& cases) {
  std::size_t n = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(cases, ec)) n += fs::exists(e.path() / "sweep_case.csv") ? 1 : 0;
  return n;
}

}  // namespace

// Every row of cases.csv is what `trajopt propagate` gives for that case run by hand, and obeys
// the geometry of orbits: an orbit through latitude φ has inclination ≥ |φ|.
TEST(Sweep, CasesCsvEqualsTheCasesRunByHand) {
  Sandbox box;
  const Result r = box.run("sweep " + small + " --out " + box.path("s").string() + " --jobs 2");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.err, "6 to run on 2 jobs")) << r.err;
  EXPECT_TRUE(contains(r.err, "ETA")) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  const auto d = csv(box.path("s/cases.csv"));
  ASSERT_EQ(d.rows.size(), 6u);
  EXPECT_EQ(d.header, (std::vector<std::string>{"case", "dir", "launch.latitude_deg", "ascent_parameters.psi_T1.value",
                                                "status", "exit_code", "reason", "feasible", "GLOM_kg",
                                                "final_inclination_deg", "insertion"}));
  const std::vector<std::pair<std::string, std::string>> expect{{"0", "40"}, {"0", "50"}, {"0", "60"},
                                                                {"21", "40"}, {"21", "50"}, {"21", "60"}};
  for (std::size_t i = 0; i < 6; ++i) {
    const auto& row = d.rows[i];
    EXPECT_EQ(row[0], std::to_string(i));
    EXPECT_EQ(row[2], expect[i].first);
    EXPECT_EQ(row[3], expect[i].second);
    EXPECT_EQ(row[4], "ok");
    EXPECT_EQ(row[5], "0");
    const fs::path by_hand = box.path("hand" + std::to_string(i));
    const Result h = box.run("propagate " + src + "/scenarios/mav_baseline.yaml --quiet --out " + by_hand.string() +
                                 " --set launch.latitude_deg=" + row[2] + " --set ascent_parameters.psi_T1.value=" + row[3]);
    ASSERT_EQ(h.code, 0) << h.err;
    auto kv = summary_of(by_hand);
    EXPECT_EQ(row[column(d, "GLOM_kg")], kv["GLOM_kg"]);
    EXPECT_EQ(row[column(d, "final_inclination_deg")], kv["final_inclination_deg"]);
    EXPECT_EQ(row[column(d, "feasible")], kv["feasible"]);
    EXPECT_GE(std::stod(row[column(d, "final_inclination_deg")]), std::abs(std::stod(row[2])));
    // The case folder holds the full result set of the case.
    EXPECT_EQ(slurp(box.path("s/cases/" + row[1] + "/trajectory.csv")), slurp(by_hand / "trajectory.csv"));
  }
}

TEST(Sweep, ARerunRunsOnlyTheCasesWithoutACompleteResult) {
  Sandbox box;
  const std::string out = box.path("s").string();
  ASSERT_EQ(box.run("sweep " + small + " --out " + out + " --jobs 2 -q").code, 0);
  const std::string first = slurp(box.path("s/cases.csv"));
  const auto d = csv(box.path("s/cases.csv"));
  // Two cases lose their result (as if the sweep had been killed while they ran).
  fs::remove(box.path("s/cases/" + d.rows[1][1] + "/sweep_case.csv"));
  fs::remove(box.path("s/cases/" + d.rows[4][1] + "/summary.csv"));
  const auto untouched = fs::last_write_time(box.path("s/cases/" + d.rows[0][1] + "/summary.csv"));
  const Result r = box.run("sweep " + small + " --out " + out + " --jobs 2");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.err, "6 cases, 4 complete (skipped), 2 to run")) << r.err;
  EXPECT_TRUE(contains(r.err, d.rows[1][1] + " ok")) << r.err;
  EXPECT_TRUE(contains(r.err, d.rows[4][1] + " ok")) << r.err;
  EXPECT_EQ(fs::last_write_time(box.path("s/cases/" + d.rows[0][1] + "/summary.csv")), untouched);
  EXPECT_EQ(slurp(box.path("s/cases.csv")), first);
  // Nothing missing: nothing runs.
  const Result again = box.run("sweep " + small + " --out " + out);
  EXPECT_TRUE(contains(again.err, "6 complete (skipped), 0 to run")) << again.err;
}

TEST(Sweep, AChangedBaseScenarioRunsEveryCaseAgain) {
  Sandbox box;
  auto scenario = [&](const std::string& payload) {
    box.write("base.yaml", "include: " + src + "/scenarios/mav_baseline.yaml\nvehicle:\n  payload_kg: " + payload + "\n");
  };
  scenario("5.0");
  const std::string file = box.write("s.yaml",
                                     "sweep:\n  scenario: base.yaml\n  command: propagate\n  summary_keys: [GLOM_kg]\n"
                                     "  axes:\n    - {key: launch.latitude_deg, values: [0, 10]}\n");
  const std::string out = box.path("out").string();
  ASSERT_EQ(box.run("sweep " + file + " --out " + out + " -q").code, 0);
  const auto before = csv(box.path("out/cases.csv"));
  scenario("6.0");  // one more kilogram of payload
  const Result r = box.run("sweep " + file + " --out " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.err, "2 cases, 0 complete (skipped), 2 to run")) << r.err;
  const auto after = csv(box.path("out/cases.csv"));
  for (std::size_t i = 0; i < 2; ++i) {  // the new scenario's result, as a direct propagate gives it
    const fs::path by_hand = box.path("hand" + std::to_string(i));
    ASSERT_EQ(box.run("propagate " + box.path("base.yaml").string() + " -q --out " + by_hand.string() +
                          " --set launch.latitude_deg=" + after.rows[i][2]).code, 0);
    EXPECT_EQ(after.rows[i][6], summary_of(by_hand)["GLOM_kg"]);
    EXPECT_NE(after.rows[i][6], before.rows[i][6]);
  }
}

TEST(Sweep, AFailingCaseIsRecordedWithItsReasonAndTheSweepGoesOn) {
  Sandbox box;
  // t_c1 = 100 s: the coast apoapsis is too low for the target (propagate exits 1, no_insertion).
  const std::string file = box.write("fail.yaml", "sweep:\n  scenario: " + src +
                                                      "/scenarios/mav_baseline.yaml\n  command: propagate\n"
                                                      "  summary_keys: [insertion]\n  axes:\n"
                                                      "    - {key: ascent_parameters.t_c1.value, values: [100, 500]}\n");
  Result r = box.run("sweep " + file + " --out " + box.path("f").string() + " --jobs 1");
  EXPECT_EQ(r.code, 1) << r.err;
  auto d = csv(box.path("f/cases.csv"));
  ASSERT_EQ(d.rows.size(), 2u);
  EXPECT_EQ(d.rows[0][3], "no_insertion");
  EXPECT_EQ(d.rows[0][4], "1");
  EXPECT_EQ(d.rows[0][5], "target orbit unreachable from the coast apoapsis");
  EXPECT_EQ(d.rows[0][6], "not reached");
  EXPECT_EQ(d.rows[1][3], "ok");
  EXPECT_EQ(d.rows[1][6], "done");
  // A failed result is a result: it is not run again.
  r = box.run("sweep " + file + " --out " + box.path("f").string());
  EXPECT_TRUE(contains(r.err, "2 complete (skipped), 0 to run")) << r.err;

  // Timeouts: an optimisation cannot end in 0.3 s; both cases are stopped, recorded, the sweep ends.
  const std::string slow = box.write("slow.yaml", "sweep:\n  scenario: " + src +
                                                      "/scenarios/mav_baseline.yaml\n  command: run\n"
                                                      "  case_timeout_s: 0.3\n  summary_keys: [GLOM_kg]\n  axes:\n"
                                                      "    - {key: launch.latitude_deg, values: [0, 10]}\n");
  const auto t0 = std::chrono::steady_clock::now();
  r = box.run("sweep " + slow + " --out " + box.path("t").string() + " --jobs 2");
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_LT(wall, 20.0);
  d = csv(box.path("t/cases.csv"));
  ASSERT_EQ(d.rows.size(), 2u);
  for (const auto& row : d.rows) {
    EXPECT_EQ(row[3], "timeout");
    EXPECT_EQ(row[5], "stopped after sweep.case_timeout_s = 0.3 s");
    EXPECT_EQ(row[6], "");  // no summary keys from an incomplete result
  }
  // A timed-out case has no complete result: the next sweep runs it again.
  r = box.run("sweep " + slow + " --out " + box.path("t").string() + " --jobs 2");
  EXPECT_TRUE(contains(r.err, "0 complete (skipped), 2 to run")) << r.err;
}

TEST(Sweep, SigintKeepsTheFinishedCasesAndTheRerunRunsTheRest) {
  Sandbox box;
  // Optimisations of ~1 s or more each, one at a time; interrupted after the first has ended.
  const std::string file = box.write("s.yaml", "sweep:\n  scenario: " + src +
                                                   "/scenarios/mav_baseline.yaml\n  command: run\n"
                                                   "  set: {optimiser.hops: 10}\n  summary_keys: [GLOM_kg]\n  axes:\n"
                                                   "    - {key: launch.latitude_deg, range: [0, 25, 5]}\n");
  const fs::path out = box.path("out");
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string err = box.path("err.txt").string();
    if (!std::freopen(err.c_str(), "w", stderr)) _exit(99);
    ::execl(exe.c_str(), exe.c_str(), "sweep", file.c_str(), "--out", out.c_str(), "--jobs", "1", (char*)nullptr);
    _exit(98);
  }
  for (int i = 0; i < 6000 && records_in(out / "cases") == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ::kill(pid, SIGINT);
  int st = 0;
  ::waitpid(pid, &st, 0);
  ASSERT_TRUE(WIFEXITED(st));
  EXPECT_EQ(WEXITSTATUS(st), 130) << slurp(box.path("err.txt"));
  const auto d = csv(out / "cases.csv");
  ASSERT_EQ(d.rows.size(), 6u);
  std::size_t ok = 0, interrupted = 0, not_run = 0;
  for (const auto& row : d.rows) {
    ok += row[3] == "ok";
    interrupted += row[3] == "interrupted";
    not_run += row[3] == "not_run";
  }
  EXPECT_GE(ok, 1u);
  EXPECT_LE(interrupted, 1u);
  EXPECT_EQ(ok + interrupted + not_run, 6u) << slurp(out / "cases.csv");
  ASSERT_LT(ok, 6u) << "the sweep ended before the interrupt";
  const Result r = box.run("sweep " + file + " --out " + out.string() + " --jobs 2");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.err, "6 cases, " + std::to_string(ok) + " complete (skipped), " + std::to_string(6 - ok) + " to run"))
      << r.err;
}

TEST(Sweep, BadSweepFilesExit2NamingFileLineAndKeyAndWriteNothing) {
  Sandbox box;
  const std::string head = "sweep:\n  scenario: " + src + "/scenarios/mav_baseline.yaml\n";
  const std::vector<std::pair<std::string, std::string>> cases{
      {head + "  axes:\n    - {key: launch.latitude_deg, values: [0]}\n  case_timeout: 5\n",
       ":5: sweep.case_timeout: unknown key (did you mean 'case_timeout_s'?)"},
      {head + "  axes:\n    - {key: launch.latitude_deg, values: []}\n", ":4: sweep.axes.1.values: axis is empty"},
      {head + "  axes:\n    - {key: launch.latitude_deg, range: [0, 10, 0]}\n", ":4: sweep.axes.1.range: range step is zero"},
      {head + "  axes:\n    - {key: launch.latitude_deg, linspace: [-30, 30, 1000]}\n"
              "    - {key: target.inclination_deg, linspace: [30, 60, 1000]}\n",
       ":3: sweep.axes: 1000000 cases (more than 10000): pass --yes to run them"},
      {head + "  axes:\n    - {key: launch.latitude_deg, values: [0]}\n    - {key: launch.latitud_deg, values: [0]}\n",
       ":5: sweep.axes.2: case 0 (launch.latitude_deg=0, launch.latitud_deg=0): launch.latitud_deg: unknown key"},
      {head + "  axes:\n    - {key: launch.latitude_deg, values: [0, 95]}\n",
       ":4: sweep.axes.1: case 1 (launch.latitude_deg=95): launch.latitude_deg:"},
  };
  for (const auto& [text, message] : cases) {
    const std::string file = box.write("bad.yaml", text);
    const Result r = box.run("sweep " + file + " --out " + box.path("out").string());
    EXPECT_EQ(r.code, 2) << text;
    EXPECT_TRUE(contains(r.err, file + message)) << r.err;
    EXPECT_FALSE(fs::exists(box.path("out"))) << text;
  }
  const Result m = box.run("sweep --merge " + box.path("nothing").string());
  EXPECT_EQ(m.code, 2);
  EXPECT_TRUE(contains(m.err, "no sweep here")) << m.err;
}

// The emitted job array, run task by task as Slurm would (SLURM_ARRAY_TASK_ID), then its merge
// job: the same cases.csv as one local sweep.
TEST(Sweep, SlurmArrayScriptRunByHandGivesTheLocalCasesCsv) {
  Sandbox box;
  ASSERT_EQ(box.run("sweep " + small + " --out " + box.path("local").string() + " -q").code, 0);
  const std::string dir = box.path("slurm").string();
  const Result e = box.run("sweep " + small + " --out " + dir + " --emit slurm");
  ASSERT_EQ(e.code, 0) << e.err;
  EXPECT_TRUE(contains(e.out, dir + "/slurm/sweep.sbatch")) << e.out;
  const std::string script = slurp(box.path("slurm/slurm/sweep.sbatch"));
  EXPECT_TRUE(contains(script, "#SBATCH --array=0-2%2\n")) << script;      // 6 cases, 2 per task, throttle 2
  EXPECT_TRUE(contains(script, "#SBATCH --time=0-00:05:00\n")) << script;  // 2 × 120 s + 60 s
  EXPECT_FALSE(fs::exists(box.path("slurm/cases")));                      // emitting runs nothing
  for (int task : {2, 0, 1}) {
    const Result t = box.sh("SLURM_ARRAY_TASK_ID=" + std::to_string(task) + " bash " + dir + "/slurm/sweep.sbatch");
    ASSERT_EQ(t.code, 0) << t.err;
    EXPECT_TRUE(contains(t.err, "2 cases, 0 complete (skipped), 2 to run")) << t.err;
  }
  EXPECT_FALSE(fs::exists(box.path("slurm/cases.csv")));  // tasks do not merge
  const Result bad = box.sh("SLURM_ARRAY_TASK_ID=3 bash " + dir + "/slurm/sweep.sbatch");
  EXPECT_EQ(bad.code, 2) << bad.err;
  const Result m = box.sh("bash " + dir + "/slurm/merge.sbatch");
  ASSERT_EQ(m.code, 0) << m.err;
  EXPECT_EQ(slurp(box.path("slurm/cases.csv")), slurp(box.path("local/cases.csv")));
}

#ifdef TRAJOPT_MPI_EXE
TEST(Sweep, MpirunOnTwoRanksGivesTheSingleProcessCasesCsv) {
  Sandbox box;
  ASSERT_EQ(box.run("sweep " + small + " --out " + box.path("one").string() + " -q").code, 0);
  const Result r = box.sh(std::string(TRAJOPT_MPIEXEC) + " --allow-run-as-root --oversubscribe -np 2 " + TRAJOPT_MPI_EXE +
                          " sweep " + small + " --out " + box.path("two").string());
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_TRUE(contains(r.err, "rank 0: sweep small_latitude_azimuth: 3 cases")) << r.err;
  EXPECT_TRUE(contains(r.err, "rank 1: sweep small_latitude_azimuth: 3 cases")) << r.err;
  EXPECT_EQ(slurp(box.path("two/cases.csv")), slurp(box.path("one/cases.csv")));
}
#endif

// scripts/plot sweep (scripts/plot_sweep.py): a line over one axis, a map over two, PNGs that are
// not empty; an unknown column is a usage error (exit 2) that names it and writes nothing.
TEST(Sweep, PlotSweepDrawsALineAndAMap) {
  if (std::system("/usr/bin/python3 -c 'import matplotlib' > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "/usr/bin/python3 cannot import matplotlib (scripts/setup installs it)";
  Sandbox box;
  ASSERT_EQ(box.run("sweep " + small + " --out " + box.path("s").string() + " -q").code, 0);
  const std::string plot = src + "/scripts/plot sweep " + box.path("s/cases.csv").string();
  Result r = box.sh(plot + " --x ascent_parameters.psi_T1.value --z final_inclination_deg --include-infeasible --out " +
                    box.path("line.png").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_GT(fs::file_size(box.path("line.png")), 10000u);
  r = box.sh(plot + " --x launch.latitude_deg --y ascent_parameters.psi_T1.value --z final_inclination_deg"
                    " --include-infeasible --out " + box.path("map.png").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_GT(fs::file_size(box.path("map.png")), 10000u);
  // Every case of this sweep is infeasible (nominal parameters): nothing to draw without the flag.
  r = box.sh(plot + " --x launch.latitude_deg --z GLOM_kg --out " + box.path("none.png").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(contains(r.err, "no feasible case")) << r.err;
  r = box.sh(plot + " --x launch.latitude_deg --z GLOM --out " + box.path("bad.png").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "no column 'GLOM'")) << r.err;
  EXPECT_FALSE(fs::exists(box.path("bad.png")));
  EXPECT_FALSE(fs::exists(box.path("none.png")));
}
