// `propagate --params` reads a plain name,value file as well as parameters.csv and rejects a
// name listed twice; `-` as the scenario reads YAML from standard input (relative paths from the
// current directory).
#include <gtest/gtest.h>

#include <string>

#include "scenario_test_util.hpp"
#include "support/slurp.hpp"

using trajopt::scenario::testing::CliRun;
using trajopt::scenario::testing::run_in;
using trajopt::scenario::testing::TempDir;

namespace {

const std::string src = TRAJOPT_SOURCE_DIR;
const std::string baseline = src + "/scenarios/mav_baseline.yaml";

}  // namespace

TEST(ParamsFile, PlainNameValueFileFliesTheSameAscentAsSet) {
  // Independent route to the same parameters: --set on the scenario's own values.
  TempDir cwd, logs;
  cwd.write("p.csv", "t_v,5\nt_c1,450\n");
  cwd.write("h.csv", "name,value\nt_v,5\nt_c1,450\n");
  const CliRun a = run_in(cwd.dir(), "propagate " + baseline + " --quiet --out a --params p.csv", logs);
  ASSERT_TRUE(a.code == 0 || a.code == 1) << a.err;
  const CliRun h = run_in(cwd.dir(), "propagate " + baseline + " --quiet --out h --params h.csv", logs);
  ASSERT_TRUE(h.code == 0 || h.code == 1) << h.err;
  const CliRun b = run_in(cwd.dir(),
                          "propagate " + baseline +
                              " --quiet --out b --set ascent_parameters.t_v.value=5 --set ascent_parameters.t_c1.value=450",
                          logs);
  ASSERT_EQ(a.code, b.code) << b.err;
  const std::string fa = trajopt::testing::slurp((cwd.dir() / "a/final_state.csv").string());
  EXPECT_FALSE(fa.empty());
  EXPECT_EQ(fa, trajopt::testing::slurp((cwd.dir() / "b/final_state.csv").string()));
  EXPECT_EQ(fa, trajopt::testing::slurp((cwd.dir() / "h/final_state.csv").string()));
}

TEST(ParamsFile, NameListedTwiceIsInvalidInput) {
  TempDir cwd, logs;
  cwd.write("p.csv", "name,value\nt_v,5\nt_c1,450\nt_v,6\n");
  const CliRun r = run_in(cwd.dir(), "propagate " + baseline + " --quiet --out out --params p.csv", logs);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "trajopt propagate: p.csv:4: t_v: listed twice (first at line 2)\n");
  EXPECT_FALSE(std::filesystem::exists(cwd.dir() / "out"));
}

TEST(ParamsFile, ValueThatIsNotAFiniteNumberIsInvalidInput) {
  TempDir cwd, logs;
  cwd.write("p.csv", "t_v,nan\n");
  const CliRun r = run_in(cwd.dir(), "propagate " + baseline + " --quiet --out out --params p.csv", logs);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "trajopt propagate: p.csv:1: t_v: value 'nan' is not a finite number\n");
}

TEST(ScenarioStdin, DashReadsTheScenarioFromStandardInput) {
  TempDir logs;
  const std::string dir = src + "/scenarios";
  const CliRun file = run_in(dir, "check mav_baseline.yaml", logs);
  ASSERT_EQ(file.code, 0) << file.err;
  const CliRun in = run_in(dir, "check - < mav_baseline.yaml", logs);
  ASSERT_EQ(in.code, 0) << in.err;
  EXPECT_EQ(in.out, file.out);
}

TEST(ScenarioStdin, ErrorsNameStandardInputAndTheLine) {
  TempDir cwd, logs;
  cwd.write("s.yaml", "name: x\nkind: falling_body\nbogus: 1\n");
  const CliRun r = run_in(cwd.dir(), "check - < s.yaml", logs);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err.rfind("trajopt check: <stdin>:3: bogus: unknown key 'bogus'", 0), 0u) << r.err;
}
