// Golden-output tests: run the real binary on each case of tests/golden/cases.csv and compare
// every CSV stored in tests/golden/<case>/ with the fresh output (trajopt's own comparison,
// with the tolerance of that case: it reflects the integrator accuracy, not looser), and the
// expectations of summary_expect.csv where a case has one.
// Regenerate with scripts/update-golden, then review the diff before committing.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "output/csv.hpp"
#include "output/csv_compare.hpp"
#include "support/slurp.hpp"

namespace fs = std::filesystem;

namespace {

using trajopt::testing::slurp;

struct GoldenCase {
  std::string name, command, scenario, args;
  double rtol = 0, atol = 0;
};

std::vector<GoldenCase> load_cases() {
  const auto doc = trajopt::output::parse_csv(slurp(fs::path(TRAJOPT_SOURCE_DIR) / "tests/golden/cases.csv"));
  std::vector<GoldenCase> cases;
  for (const auto& r : doc.rows)
    cases.push_back({r[0], r[1], r[2], r[3], std::stod(r[4]), std::stod(r[5])});
  return cases;
}

class Golden : public ::testing::TestWithParam<GoldenCase> {};

TEST_P(Golden, OutputsMatch) {
  const GoldenCase& c = GetParam();
  const fs::path src(TRAJOPT_SOURCE_DIR);
  const fs::path golden = src / "tests/golden" / c.name;
  ASSERT_TRUE(fs::is_directory(golden)) << golden << " missing: run scripts/update-golden";
  const fs::path out = fs::temp_directory_path() / ("trajopt_golden_" + c.name + "_" + std::to_string(::getpid()));
  fs::remove_all(out);
  const std::string cmd = std::string(TRAJOPT_EXE) + " " + c.command + " " + (src / c.scenario).string() +
                          " --quiet --out " + out.string() + " " + c.args + " > " + out.string() + ".log 2>&1";
  const int rc = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(rc)) << cmd;
  ASSERT_EQ(WEXITSTATUS(rc), 0) << cmd << "\n" << slurp(out.string() + ".log");
  int compared = 0;
  // summary_expect.csv (hand-written, for a run whose path may legitimately move, e.g. an MBH
  // optimum along its flat valley): rows key,value[,rtol,atol] checked against summary.csv —
  // numerically when a tolerance is given, as text otherwise.
  if (fs::exists(golden / "summary_expect.csv")) {
    const auto expect = trajopt::output::parse_csv(slurp(golden / "summary_expect.csv"));
    std::map<std::string, std::string> summary;
    for (const auto& r : trajopt::output::parse_csv(slurp(out / "summary.csv")).rows)
      if (r.size() >= 2) summary[r[0]] = r[1];
    for (const auto& r : expect.rows) {
      ASSERT_GE(r.size(), 2u);
      const auto it = summary.find(r[0]);
      ASSERT_NE(it, summary.end()) << "summary.csv has no key " << r[0];
      if (r.size() >= 4 && !r[2].empty()) {
        const double v = std::stod(it->second), e = std::stod(r[1]);
        EXPECT_LE(std::fabs(v - e), std::stod(r[3]) + std::stod(r[2]) * std::fabs(e)) << r[0] << " = " << it->second;
      } else {
        EXPECT_EQ(it->second, r[1]) << r[0];
      }
    }
    ++compared;
  }
  for (const auto& entry : fs::directory_iterator(golden)) {
    if (entry.path().extension() != ".csv" || entry.path().filename() == "summary_expect.csv") continue;
    const fs::path actual = out / entry.path().filename();
    ASSERT_TRUE(fs::exists(actual)) << actual << " was not written";
    trajopt::output::CompareOptions opt;
    opt.rtol = c.rtol;
    opt.atol = c.atol;
    const auto r = trajopt::output::compare_csv(trajopt::output::parse_csv(slurp(entry.path())),
                                                trajopt::output::parse_csv(slurp(actual)), opt);
    EXPECT_TRUE(r.equal) << entry.path().filename() << ":\n" << r.summary();
    ++compared;
  }
  EXPECT_GT(compared, 0) << "no golden CSV files in " << golden;
  fs::remove_all(out);
  fs::remove(out.string() + ".log");
}

INSTANTIATE_TEST_SUITE_P(Cases, Golden, ::testing::ValuesIn(load_cases()),
                         [](const ::testing::TestParamInfo<GoldenCase>& info) { return info.param.name; });
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(Golden);

}  // namespace
