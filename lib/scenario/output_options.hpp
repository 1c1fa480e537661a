#pragma once
// The scenario's `output` section. Defaults are the members' initialisers; every key is one row
// of output_options (docs/architecture.md).
#include <optional>
#include <string>
#include <vector>

#include "core/options.hpp"

namespace trajopt::scenario {

struct Output {
  double sample_step_s = 1.0;
  std::vector<double> times_s;  // extra sample instants (strictly increasing, ≥ 0)
  bool steps = false;           // write steps.csv (one row per integration step)

  std::optional<core::OptionError> check() const;
  bool IsValid(std::string* error) const { return core::report(check(), error); }
  friend bool operator==(const Output&, const Output&) = default;
};

namespace option_rows {
inline const core::Option<Output> output_options[] = {
    {.key = "sample_step_s", .member = &Output::sample_step_s, .range = core::positive(), .unit = "s",
     .doc = "regular sampling of trajectory.csv; at most 10000000 grid rows (below)"},
    {.key = "times_s", .member = &Output::times_s, .range = core::at_least(0), .unit = "s",
     .doc = "extra sample instants", .flags = core::increasing | core::omit_empty},
    {.key = "steps", .member = &Output::steps,
     .doc = "also write `steps.csv` (`propagate`, `run`): one row per integration step — "
            "`step,t_s,h_s,step_size_s,h_max_s,ended_by,phase` (start, accepted length, the step the integrator took, "
            "the limit it was offered, what ended it: `control`, `time_event`, `state_event`, `end`)"},
};
}  // namespace option_rows
using option_rows::output_options;

inline std::optional<core::OptionError> Output::check() const { return core::check_ranges<Output>(*this, output_options); }

}  // namespace trajopt::scenario
