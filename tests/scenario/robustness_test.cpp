// "A scenario never crashes the program": every truncation and many random byte
// corruptions of the shipped baseline either load or raise ScenarioError — nothing else.
#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <sstream>

#include "scenario/load.hpp"
#include "scenario_test_util.hpp"
#include "support/slurp.hpp"

using namespace trajopt::scenario;
using trajopt::scenario::testing::TempDir;

namespace {

using trajopt::testing::slurp;

// Returns true if loaded, false on ScenarioError; any other exception fails the test.
bool try_load(const std::string& path) {
  try {
    (void)load_scenario(path);
    return true;
  } catch (const ScenarioError& e) {
    EXPECT_FALSE(std::string(e.what()).empty());
    return false;
  }
}

void fuzz(const std::string& name, const std::string& ext) {
  const std::string scen = std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/";
  std::string text = slurp(scen + name + ext);
  ASSERT_FALSE(text.empty());
  // Includes are relative: put the corrupted copies next to the original's folder structure.
  TempDir t;
  const std::string include_fix = std::string(TRAJOPT_SOURCE_DIR) + "/configs/";
  std::string fixed = text;
  for (std::size_t p; (p = fixed.find("../configs/")) != std::string::npos;)
    fixed.replace(p, 11, include_fix);
  const std::string path = t.path("x" + ext);
  for (std::size_t n = 0; n < fixed.size(); n += 7) {
    std::ofstream(path, std::ios::binary) << fixed.substr(0, n);
    static_cast<void>(try_load(path));  // must return (accept or reject), never crash
  }
  std::mt19937 rng(12345);
  for (int k = 0; k < 300; ++k) {
    std::string c = fixed;
    const int edits = 1 + static_cast<int>(rng() % 3);
    for (int e = 0; e < edits; ++e) c[rng() % c.size()] = static_cast<char>(rng() % 256);
    std::ofstream(path, std::ios::binary) << c;
    static_cast<void>(try_load(path));  // must return (accept or reject), never crash
  }
  std::ofstream(path, std::ios::binary) << fixed;
  EXPECT_TRUE(try_load(path));  // the un-corrupted copy loads
}

}  // namespace

TEST(ScenarioRobustness, TruncatedAndCorruptedYamlNeverCrash) { fuzz("mav_baseline", ".yaml"); }
TEST(ScenarioRobustness, TruncatedAndCorruptedIniNeverCrash) { fuzz("mav_baseline", ".ini"); }
