#pragma once
// A scenario that both `check` and `run` must reject with exit 2 and exactly
// "trajopt <cmd>: s.yaml:<line>: <key>: <message>", writing nothing.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "scenario/scenario_test_util.hpp"

namespace trajopt::testing {

// s.yaml = "include: <include>\n" + body, in a fresh directory.
inline void expect_check_and_run_reject(const std::string& include, const std::string& body, int line,
                                        const std::string& key, const std::string& message) {
  for (const std::string cmd : {"check", "run"}) {
    scenario::testing::TempDir cwd, logs;
    cwd.write("s.yaml", "include: " + include + "\n" + body);
    const auto r = scenario::testing::run_in(cwd.dir(), cmd + " s.yaml" + (cmd == "check" ? "" : " --quiet --out out"), logs);
    EXPECT_EQ(r.code, 2) << cmd << " " << key << ": " << r.err;
    EXPECT_EQ(r.err, "trajopt " + cmd + ": s.yaml:" + std::to_string(line) + ": " + key + ": " + message + "\n");
    EXPECT_FALSE(std::filesystem::exists(cwd.dir() / "out")) << cmd << " " << key;
  }
}

}  // namespace trajopt::testing
