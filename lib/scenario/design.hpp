#pragma once
// Program mode (docs/formulation.md "Program mode"): design variables over an explicit-mode
// ascent. Each variable is bound to ONE numeric quantity of the scenario; the loader resolves the
// binding once (resolve_binding) into a typed target, and an evaluation writes the variable's
// value into a copy of the scenario (bound_value) before it builds the ODE configuration.
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace trajopt::scenario {

struct Scenario;

// Indices are 0-based here; binding_key() prints them 1-based, as the scenario keys are written.
struct BurnStart { std::size_t burn = 0; friend bool operator==(const BurnStart&, const BurnStart&) = default; };
struct BurnDuration { std::size_t burn = 0; friend bool operator==(const BurnDuration&, const BurnDuration&) = default; };
struct PhaseEnd { std::size_t phase = 0; friend bool operator==(const PhaseEnd&, const PhaseEnd&) = default; };
enum class AngleField { elevation, azimuth, epsilon, psi };
// Value of node `node` of a phase's angle programme (a constant angle is its node 0).
struct AngleNode {
  std::size_t phase = 0;
  AngleField field = AngleField::elevation;
  std::size_t node = 0;
  bool constant = false;  // the whole (constant) angle, written without .deg.K
  friend bool operator==(const AngleNode&, const AngleNode&) = default;
};
// Coefficient a (offset) or b (rate, 1/s) of a linear_tangent phase: tan θ = a + b (t − t_start).
struct TangentOffset { std::size_t phase = 0; friend bool operator==(const TangentOffset&, const TangentOffset&) = default; };
struct TangentRate { std::size_t phase = 0; friend bool operator==(const TangentRate&, const TangentRate&) = default; };
// A stage's thrust_n, or its vacuum_thrust_n (vacuum form: the binding names that key).
struct StageThrust {
  std::size_t stage = 0;
  bool vacuum = false;
  friend bool operator==(const StageThrust&, const StageThrust&) = default;
};

using Binding = std::variant<BurnStart, BurnDuration, PhaseEnd, AngleNode, TangentOffset, TangentRate, StageThrust>;

struct DesignVariable {
  std::string name;
  Binding target;
  double value = 0;  // written into the bound quantity at load time: the start of the search
  double lower = 0, upper = 0;
  double scale = 1;  // typical magnitude (> 0), the optimiser's scaling
  friend bool operator==(const DesignVariable&, const DesignVariable&) = default;
};

// What `run` optimises in program mode; every variant is evaluated at the end of the
// propagation (the last burn's cutoff with propagation.stop_at cutoff). max_payload: the lift-off
// mass is fixed (vehicle.initial_mass_kg) and the payload is what the stages and element groups
// leave of it (docs/formulation.md §8).
enum class Objective { max_final_mass, min_propellant, min_glom, max_payload };

struct Design {
  Objective objective = Objective::max_final_mass;
  std::vector<DesignVariable> variables;
  // Stages (0-based, never the last) that separate at the end of their last burn because the
  // scenario gives them no separation_s: they keep doing so when a burn is a variable.
  std::vector<std::size_t> separation_follows_burns;
  friend bool operator==(const Design&, const Design&) = default;
};

// The binding of a dotted scenario key (as `--set` writes it, 1-based: burns.2.duration_s,
// guidance.phases.3.until_s, guidance.phases.2.elevation_deg.deg.1 (node 1; a constant angle
// is guidance.phases.2.elevation_deg), guidance.phases.4.tan_a / tan_b_per_s,
// vehicle.stages.2.thrust_n), checked against the scenario s; on failure nullopt and `why`.
std::optional<Binding> resolve_binding(std::string_view key, const Scenario& s, std::string& why);
// The key a binding was written as (resolve_binding's inverse).
std::string binding_key(const Binding& b);
// The bound quantity in s (valid for any s the binding was resolved against).
double& bound_value(Scenario& s, const Binding& b);
double bound_value(const Scenario& s, const Binding& b);
// The physical domain of the bound quantity: lower limit and whether it is strict (times,
// durations and thrusts; angles and coefficients are unbounded: −inf).
struct Domain {
  double lower = 0;
  bool strict = false;
  const char* what = "";
};
Domain binding_domain(const Binding& b);
// Unit of the bound quantity (parameters.csv): s, deg, 1, 1/s, N.
const char* binding_unit(const Binding& b);

// x (one value per design variable, in order) written into s, separations re-derived.
void apply_design(Scenario& s, const Design& d, const double* x);
// Empty, or why the quantity bound by b now breaks the time order of s (burns in order without
// overlap, phase ends increasing), as the loader checks it.
std::string order_problem(const Scenario& s, const Binding& b);

std::string_view to_string(Objective);

}  // namespace trajopt::scenario
