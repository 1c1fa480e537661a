#pragma once
// Checks of a steps.csv written by the real binary (output.steps: true) against the other
// result files of the same run: the steps tile [t_start, t_end] without gap or overlap, each
// step is within the limit it was offered, what ended it is consistent with its numbers, and
// every recorded event instant is the start of a step (the integrator stops at events).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "output/csv.hpp"

namespace trajopt::testing {

inline void expect_steps_tile_the_run(const output::CsvDocument& steps, double t_start, double t_end,
                                      const std::vector<double>& event_times) {
  const std::vector<std::string> columns{"step", "t_s", "h_s", "step_size_s", "h_max_s", "ended_by", "phase"};
  ASSERT_EQ(steps.header, columns);
  ASSERT_FALSE(steps.rows.empty());
  const double eps = 1e-12 * std::max(1.0, std::abs(t_end));
  std::vector<double> starts;
  for (std::size_t i = 0; i < steps.rows.size(); ++i) {
    const auto& r = steps.rows[i];
    ASSERT_EQ(r.size(), columns.size());
    EXPECT_EQ(r[0], std::to_string(i + 1));
    const double t = std::stod(r[1]), h = std::stod(r[2]), taken = std::stod(r[3]), h_max = std::stod(r[4]);
    const std::string& by = r[5];
    starts.push_back(t);
    EXPECT_GT(h, 0.0) << "step " << i + 1;
    EXPECT_LE(taken, h_max) << "step " << i + 1;
    const double next = i + 1 < steps.rows.size() ? std::stod(steps.rows[i + 1][1]) : t_end;
    EXPECT_NEAR(t + h, next, eps) << "step " << i + 1 << " does not end where the next starts";
    if (by == "control") EXPECT_LT(taken, h_max) << "step " << i + 1;
    else if (by == "time_event" || by == "end") EXPECT_EQ(taken, h_max) << "step " << i + 1;
    else EXPECT_EQ(by, "state_event") << "step " << i + 1;
    EXPECT_FALSE(r[6].empty()) << "step " << i + 1;
  }
  EXPECT_EQ(starts.front(), t_start);
  for (const double te : event_times) {
    if (te >= t_end) continue;
    const auto it = std::lower_bound(starts.begin(), starts.end(), te - eps);
    EXPECT_TRUE(it != starts.end() && std::abs(*it - te) <= eps) << "no step starts at the event at t = " << te;
  }
}

}  // namespace trajopt::testing
