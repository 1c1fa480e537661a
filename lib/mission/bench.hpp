#pragma once
// `trajopt bench` core (cpu_times.csv; docs/performance.md): CPU time and final-state accuracy of one
// scenario's propagation per integrator setting, against a reference solution of the same ODE.
//
//   settings = bench_settings(grid);                            // grid: app/bench_lists.hpp
//   BenchReport rep = run_bench(scenario, settings, config);   // never throws for numerics
//
// What is propagated: file-defined scenarios (falling_body, kepler, lowthrust, explicit-mode
// ascents) the system of mission::visit_system; parameter-mode ascents the explicit AscentConfig
// of the nominal parameters with the insertion reserve computed ONCE (self-consistent, with the
// scenario's own integrator) and then held fixed, so every setting integrates the same ODE
// (the lift-off mass depends on the reserve).
//
// Per setting: the scenario's integrator block with method/order/tolerance/step_s replaced
// (absolute tolerances, step limits, safety factors stay as in the scenario); one warm-up
// propagation (not timed into the statistics; it gives steps, RHS evaluations and the final
// state), then `repeat` timed propagations — thread CPU time around stepper construction +
// propagation — reported as median and minimum.
//
// Errors: Euclidean norm of the final position / velocity difference and the absolute mass
// difference (0 for systems without a mass state), in the Cartesian columns of final_state.csv
// (trajectory_row), against the reference:
//   primary     DOPRI8(7), rtol 1e-14, atol 1e-9 m / 1e-12 m/s / 1e-12 kg (other 1e-15)
//   cross-check TSI order 30, tolerance 1e-15, the same absolute tolerances
// The primary is used; if it fails, the cross-check. Their mutual difference is reported: it
// bounds how far below it the errors of the table mean anything.
// A failed propagation in one setting gives NaN errors in its row (status/message in BenchRow)
// and does not stop the bench.
#include <atomic>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "output/result_tables.hpp"
#include "scenario/scenario.hpp"

namespace trajopt::mission {

// What to bench; an empty list takes its default.
struct BenchGrid {
  std::vector<scenario::Method> methods;  // empty: rk4, rkf45, rkf78, dopri87, tsi
  std::vector<int> orders;                // TSI orders (0 = auto); empty: 10, 15, 20, 25, 30
  std::vector<double> tolerances;         // adaptive methods; empty: 1e-6, 1e-8, 1e-10, 1e-12, 1e-14
  std::vector<double> steps;              // RK4 step sizes [s]; empty: 1, 0.5, 0.25, 0.1
};

struct BenchSetting {
  scenario::Method method = scenario::Method::rkf78;
  int order = 0;           // TSI only; 0 = auto (the order from the tolerance)
  double tolerance = 0.0;  // adaptive methods (0 for RK4)
  double step_s = 0.0;     // RK4 step (0 for adaptive: the scenario's initial step is used)
  std::string label() const;  // e.g. "rk4 h=0.25 s", "tsi order 20 tol=1e-10"
};

// Every integrator × (TSI order) × tolerance, or × step for RK4, in the order of the lists.
std::vector<BenchSetting> bench_settings(const BenchGrid& grid);

// The scenario integrator block for one setting.
scenario::Integrator integrator_for(const scenario::Integrator& base, const BenchSetting& s);

struct FinalState {
  bool ok = false;
  std::string status;   // integrators::to_string(PropagationStatus)
  std::string message;
  double t_s = 0.0;
  double position_m[3] = {0, 0, 0};
  double velocity_mps[3] = {0, 0, 0};
  double mass_kg = 0.0;
  long long steps = 0, rejected_steps = 0, rhs_evaluations = 0;
};

struct StateDifference {
  double position_m = 0, velocity_mps = 0, mass_kg = 0;
};
StateDifference difference(const FinalState& a, const FinalState& b);

struct BenchReference {
  std::string method;       // description of the primary settings
  std::string cross_check;  // description of the cross-check settings
  FinalState primary, secondary;
  bool ok = false;          // a usable reference exists
  std::string used;         // "primary", "cross_check" or "none"
  StateDifference candidates_difference;  // primary vs cross-check (NaN if either failed)
  const FinalState& state() const { return used == "cross_check" ? secondary : primary; }
};

struct BenchRow {
  BenchSetting setting;
  output::CpuTimeRow row;
  bool ok = false;
  std::string status, message;
};

// cpu_times.csv's order column of a setting: the TSI order, "auto", or empty for RK.
std::string order_column(const BenchSetting& s);

struct BenchConfig {
  int repeat = 5;
  std::function<void(std::string_view)> progress;  // one line per setting; may be empty
  // Polled between propagations (and inside each): once raised, the bench ends with the settings
  // completed so far (BenchReport::interrupted). nullptr: never.
  const std::atomic<bool>* stop = nullptr;
};

struct BenchReport {
  std::string system;   // e.g. "ascent (explicit)", "ascent (parameters, reserve fixed)"
  double insertion_reserve_kg = -1;  // parameter-mode ascents: the fixed reserve
  BenchReference reference;
  std::vector<BenchRow> rows;
  int failed = 0;       // settings whose propagation failed
  bool interrupted = false;  // BenchConfig::stop ended it: rows holds the completed settings
};

// Throws std::invalid_argument for model inconsistencies the scenario layer cannot see.
BenchReport run_bench(const scenario::Scenario& s, const std::vector<BenchSetting>& settings,
                      const BenchConfig& config);

}  // namespace trajopt::mission
