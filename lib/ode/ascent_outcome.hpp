#pragma once
// How an ascent propagation ended, filled by AscentSystem's observer hooks during the
// propagation (mission/propagation_run.hpp): the terminal event (insertion or why not), the
// state just before the insertion burn, and the path extrema located on the solution
// (ode/path_extrema.hpp, docs/formulation.md §10).
#include <array>

#include "ode/path_extrema.hpp"

namespace trajopt::ode {

// The terminal event of the propagation (running: none yet, e.g. the end time or a failure).
enum class AscentEnd {
  running,
  end_time,               // the configured end time (end.end_time_s)
  impact,                 // below the pad
  apoapsis,               // the apoapsis stop without an insertion burn
  insertion,              // the insertion burn at the coast apoapsis (or at a descending last burnout)
  insertion_short,        // the same, short of propellant (the burn used all there was)
  insertion_unreachable,  // at the apoapsis, but the target orbit cannot be reached from there
};

// The path extrema of one propagation as plain numbers (0 where not tracked; NaN where tracked
// but never evaluated, e.g. the altitude of an ascent that never leaves its vertical rise).
struct PathExtremaValues {
  double max_dynamic_pressure_pa = 0;
  double max_sensed_acceleration_mps2 = 0;
  double min_altitude_after_rise_m = 0;
};

struct AscentOutcome {
  AscentEnd end = AscentEnd::running;
  // The apoapsis stop or insertion happened at a last burnout that was already descending
  // (r·v ≤ 0), not at a located apoapsis.
  bool descending = false;
  // The state just before the insertion burn (or the apoapsis stop); valid when has_pre_burn.
  std::array<double, 7> pre_burn_x{};
  bool has_pre_burn = false;
  // Path extrema; tracked only when track_path is set before the propagation (each accepted
  // point costs two right-hand-side evaluations).
  bool track_path = false;
  RunningExtremum max_dynamic_pressure_pa{+1.0};
  RunningExtremum max_sensed_acceleration_mps2{+1.0};  // |non-gravitational acceleration|
  RunningExtremum min_altitude_after_rise_m{-1.0};     // from the end of the vertical rise on
  // The previous accepted point (start of the current smooth interval's last piece).
  bool has_prev = false;
  double t_prev = 0;
  std::array<double, 7> x_prev{};
  std::array<PathSample, 3> path_prev{};  // q, acceleration, altitude

  PathExtremaValues path_values() const {
    if (!track_path) return {};
    return {max_dynamic_pressure_pa.extremum().value, max_sensed_acceleration_mps2.extremum().value,
            min_altitude_after_rise_m.extremum().value};
  }
  // The propagation ended at the insertion point (the burn may still have been impossible).
  bool at_insertion() const {
    return end == AscentEnd::insertion || end == AscentEnd::insertion_short || end == AscentEnd::insertion_unreachable;
  }
};

}  // namespace trajopt::ode
