#pragma once
// Types shared by every integrator (RK family and TSI) and the event-aware propagation driver.
//
// A Stepper<Sys> (RK4, embedded RK pairs, TSI) provides:
//   using State = Eigen::Matrix<double, Sys::N, 1>;
//   void reset(double t0, const State& x0, double h0);      before a propagation / after an event
//   StepStatus step(const Sys&, const typename Sys::Mode&, double t, const State& x,
//                   double h_max, double& h_taken, State& x_new);
//       advances by 0 < h_taken ≤ h_max (adaptive steppers pick h from their controller and
//       never exceed h_max; RK4 takes min(step_s, h_max)); rejected attempts are retried inside.
//   void dense(double t, State& x) const;   state at t ∈ [t0, t0+h_taken] of the last step
//   StepStatus state_at(const Sys&, const typename Sys::Mode&, double t, State& x);
//       the state at t inside the last step with the method's full accuracy (RK: one step of
//       size t − t0 from the step start; TSI: the Taylor polynomial) — used to land on events
//   const IntegratorCounters& counters() const;
#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include "core/options.hpp"

namespace trajopt::integrators {

enum class StepStatus {
  ok,
  step_underflow,  // the controller asked for a step below min_step_s
  non_finite,      // NaN/Inf in the state or the right-hand side
  max_steps,       // step budget exhausted
};

std::string_view to_string(StepStatus s);

struct IntegratorCounters {
  std::int64_t steps = 0;            // accepted steps
  std::int64_t rejected_steps = 0;
  std::int64_t rhs_evaluations = 0;  // RK: RHS calls; TSI: Taylor-coefficient evaluations
  // Of the propagation driver's result only: RHS calls made for output samples alone, not
  // counted in rhs_evaluations (the solution is the same whatever the output grid).
  std::int64_t output_rhs_evaluations = 0;
  void clear() { *this = {}; }
};

// Step-size control shared by the adaptive methods. Error test per component:
//   |e_i| ≤ atol_i + rtol·max(|x_i|, |x_new_i|)
struct ToleranceSettings {
  double rtol = 1e-10;
  double atol_position_m = 1e-6;
  double atol_velocity_mps = 1e-9;
  double atol_mass_kg = 1e-9;
  double atol_other = 1e-12;  // components outside the r/v/m blocks
  friend bool operator==(const ToleranceSettings&, const ToleranceSettings&) = default;
};

struct StepControl {
  double initial_step_s = 1.0;  // RK4: the step
  double min_step_s = 1e-12;
  double max_step_s = 1e6;
  double safety = 0.9;
  double max_growth = 5.0;
  double min_shrink = 0.2;
  std::int64_t max_steps = 10'000'000;
  friend bool operator==(const StepControl&, const StepControl&) = default;
};

enum class Method { rk4, rkf45, rkf78, dopri87, tsi };
// TSI step-size rule and a-posteriori step check (taylor/taylor_stepper.hpp).
enum class StepSizeRule { jorba_zou, scott_martini };
enum class StepCheck { none, defect };
inline constexpr std::array<std::string_view, 5> method_names{"rk4", "rkf45", "rkf78", "dopri87", "tsi"};
inline constexpr std::array<std::string_view, 2> step_size_rule_names{"jorba_zou", "scott_martini"};
inline constexpr std::array<std::string_view, 2> step_check_names{"none", "defect"};
inline std::string_view to_string(Method m) { return method_names[static_cast<std::size_t>(m)]; }
inline std::string_view to_string(StepSizeRule r) { return step_size_rule_names[static_cast<std::size_t>(r)]; }
inline std::string_view to_string(StepCheck c) { return step_check_names[static_cast<std::size_t>(c)]; }

inline constexpr int max_tsi_order = 100;

// The scenario's `integrator` section: the method, its tolerances and step control (the
// stepper constructors take the two bases as they are) and the TSI settings. Defaults are the
// members' initialisers; every key is one row of integrator_options below (docs/architecture.md).
struct IntegratorOptions : ToleranceSettings, StepControl {
  Method method = Method::rkf78;
  int order = 0;  // TSI order 1..max_tsi_order; 0 = auto (chosen from the tolerance)
  StepSizeRule tsi_step_rule = StepSizeRule::jorba_zou;
  StepCheck tsi_step_check = StepCheck::none;
  bool tsi_compile = false;  // TSI expansions by compiled kernels (taylor/compiled_kernel.hpp)

  // The ranges of integrator_options and min_step_s ≤ max_step_s.
  std::optional<core::OptionError> check() const;
  bool IsValid(std::string* error) const { return core::report(check(), error); }
  friend bool operator==(const IntegratorOptions&, const IntegratorOptions&) = default;
};

namespace option_rows {
using O = IntegratorOptions;
inline const core::Option<O> integrator_options[] = {
    {.key = "method", .member = core::choice<O, &O::method>(method_names), .doc = "method", .subject = "integrator method"},
    {.key = "order", .member = &O::order, .range = core::between(1, max_tsi_order),
     .doc = "TSI order (`auto`: chosen from the tolerance; the Scenario stores 0). Ignored by RK methods",
     .flags = core::zero_is_auto, .subject = "TSI order"},
    {.key = "tolerance", .member = &O::rtol, .range = core::between(0, 1, true, true),
     .doc = "relative tolerance of adaptive methods. RK: a step is accepted when every component's error estimate "
            "satisfies \\|e_i\\| ≤ atol_i + rtol·max(\\|x_i\\|, \\|x_new_i\\|) (the larger of the state before and after the "
            "step, as in Hairer–Nørsett–Wanner); TSI: per block, atol_b + rtol·max_i∈b \\|x_i\\| against the block's last "
            "two Taylor coefficients"},
    {.key = "step_s", .member = &O::initial_step_s, .range = core::positive(), .unit = "s",
     .doc = "RK4 step; initial step of adaptive methods"},
    {.key = "atol_position_m", .member = &O::atol_position_m, .range = core::positive(), .unit = "m",
     .doc = "absolute tolerance, position block"},
    {.key = "atol_velocity_mps", .member = &O::atol_velocity_mps, .range = core::positive(), .unit = "m/s",
     .doc = "absolute tolerance, velocity block"},
    {.key = "atol_mass_kg", .member = &O::atol_mass_kg, .range = core::positive(), .unit = "kg",
     .doc = "absolute tolerance, mass"},
    {.key = "atol_other", .member = &O::atol_other, .range = core::positive(),
     .doc = "absolute tolerance of the other state components (the USM7 quaternion, of scale 1)"},
    {.key = "min_step_s", .member = &O::min_step_s, .range = core::positive(), .unit = "s",
     .doc = "smallest step (≤ max_step_s) before failing"},
    {.key = "max_step_s", .member = &O::max_step_s, .range = core::positive(), .unit = "s", .doc = "largest step"},
    {.key = "safety", .member = &O::safety, .range = core::between(0, 1, true, false), .doc = "step-size safety factor"},
    {.key = "max_growth", .member = &O::max_growth, .range = core::at_least(1), .doc = "largest step growth per step"},
    {.key = "min_shrink", .member = &O::min_shrink, .range = core::between(0, 1, true, false),
     .doc = "smallest step shrink factor per rejection"},
    {.key = "max_steps", .member = &O::max_steps, .range = core::at_least(1),
     .doc = "step budget; ≤ 10000000 with `output.steps: true` (one steps.csv row per step)"},
    {.key = "tsi_step_rule", .member = core::choice<O, &O::tsi_step_rule>(step_size_rule_names),
     .doc = "TSI step-size rule", .subject = "TSI step rule"},
    {.key = "tsi_step_check", .member = core::choice<O, &O::tsi_step_check>(step_check_names),
     .doc = "a-posteriori check of every TSI step: `defect` estimates the local error from p'(h) − f(p(h)) at the step "
            "end (one RHS call) and retakes the step shorter from the same expansion when it exceeds the tolerance "
            "(`rejected_steps` in summary.csv)",
     .subject = "TSI step check"},
    {.key = "tsi_compile", .member = &O::tsi_compile,
     .doc = "TSI expansions by compiled kernels: each tape's recurrences written out as C++, compiled once per machine "
            "by the system compiler (`TRAJOPT_CXX`, else `c++`) into `TRAJOPT_KERNEL_CACHE` (else "
            "`~/.cache/trajopt/kernels`) and loaded; the same coefficients bit for bit; falls back to the interpreter, "
            "with a warning, if no compiler works"},
};
}  // namespace option_rows
using option_rows::integrator_options;

inline std::optional<core::OptionError> IntegratorOptions::check() const {
  if (auto e = core::check_ranges<IntegratorOptions>(*this, integrator_options)) return e;
  if (min_step_s > max_step_s)
    return core::OptionError{"max_step_s",
                             "min_step_s " + core::message_number(min_step_s) + " is greater than max_step_s " +
                                 core::message_number(max_step_s),
                             "min_step_s"};
  return std::nullopt;
}

}  // namespace trajopt::integrators
