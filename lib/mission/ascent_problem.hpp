#pragma once
// The lowest-GLOM MAV ascent as an optimise::Problem (docs/formulation.md §2–§3).
//
// Variables x: the ACTIVE ascent parameters (scenario ascent_parameters with active: true, in
// seed order, scenario/ascent_parameters.hpp) followed by the insertion reserve [kg] (stage-2
// propellant kept for the impulsive insertion burn). Fixed parameters keep their value.
// Bounds: the scenario's; eps_T1 (the tilt of the first control phase from the vertical, by
// construction of ascent_from_scenario.hpp) is also bounded above by the launch constraint
// target.max_launch_angle_from_vertical_deg; the reserve lies in [0, payload + stage-2 inert]
// (enough for an insertion Δv of g0·Isp·ln 2 ≈ 2.2 km/s).
//
// Every evaluation is one full propagation with the scenario's integrator (no trajectory rows)
// and returns, normalised to O(1) in each
// quantity's own unit:
//   objective   GLOM / objective_scale_kg (100 kg)
//   eq[0]       (coast apoapsis radius − a(1 − e)) / 1 km      (Petrovic-LS eq. 6.12; target
//               periapsis radius of the parameters a, e)
//   ineq[0]     insertion propellant needed − reserve  [kg]    (eq. 6.15 with corrected 6.14)
//   ineq[1]     (i − i_target) − tolerance  [deg]              |i − i_target| ≤ tolerance as
//   ineq[2]     (i_target − i) − tolerance  [deg]              two smooth inequalities
//   ineq[3]     eps_T1 − max launch angle  [deg]               (also a bound when eps_T1 is active)
//   ineq[4]     −(r̂·v) at the insertion burn  [m/s]           the burn happens at a true apoapsis,
//               not at a burnout that is already descending (which the ODE also "inserts" at)
//   then, each only if the target sets its limit (path_constraint_records; extrema located on
//   the solution, not on output rows: docs/formulation.md §10):
//               (max q − max_dynamic_pressure_pa) / 1 kPa
//               (max sensed acceleration − max_acceleration_mps2) / 1 m/s²
//               (min_altitude_m − min altitude after the vertical rise) / 1 km
// i_target is the parameter `i` (defaults to target.inclination_deg). An ascent that does not
// insert is still an ordinary (infeasible) evaluation where every constraint is known
// (AscentEvaluation::constraints_known): a last burnout already descending inserts there and
// ineq[4] is its descent rate; a final coast still climbing at the end time on a bound orbit
// has its apoapsis, burn and inclination predicted from the two-body orbit (such a point is a
// failure if the prediction would be feasible: only an insertion can be); a target orbit out of
// reach from the apoapsis has the apoapsis miss and a continued burn. Otherwise (impact, unbound
// orbit, numerical failure) it gives Evaluation::failure() with the reason, the GLOM objective
// (always computable from the parameters), the apoapsis violation when the apoapsis is known and
// a finite penalty for the rest. evaluate() never throws.
#include <memory>
#include <string>
#include <vector>

#include "mission/ascent_evaluation.hpp"
#include "optimise/problem.hpp"
#include "output/result_tables.hpp"
#include "scenario/scenario.hpp"

namespace trajopt::mission {

// One constraint of the problem in its own terms (reports: summary.csv, stderr): the achieved
// `value` must be equal to, at most or at least `target`, missing it by no more than
// `tolerance` (optimiser.constraint_tolerance in this unit); `normalised` is what the solver
// sees (the h_i or g_j of evaluation_of, with the failure penalty where nothing is known).
struct ConstraintRecord {
  enum class Relation { equal, at_most, at_least };
  std::string name;
  Relation relation = Relation::equal;
  double value = 0, target = 0, tolerance = 0;
  std::string unit;
  double normalised = 0;
  bool known = true;  // false: the evaluation could not tell (impact, unbound orbit, failure)

  double violation() const;  // in `unit`, ≥ 0; NaN when not known
  bool satisfied() const { return known && violation() <= tolerance; }
};
const char* to_string(ConstraintRecord::Relation r);  // "=", "<=", ">="

// The path-limit constraints of target `t` (max q, max sensed acceleration, min altitude after
// the vertical rise, in that order, each only where set) on the located extrema `v`; shared by
// both problems. Normalised by 1 kPa, 1 m/s², 1 km; known = false (or a non-finite value) gives
// the failure penalty.
inline constexpr double acceleration_unit_mps2 = 1.0;
inline constexpr double altitude_unit_m = 1000.0;
std::vector<ConstraintRecord> path_constraint_records(const scenario::Target& t, const ode::PathExtremaValues& v,
                                                      double tolerance, bool known);

class AscentProblem final : public optimise::Problem {
 public:
  static constexpr double objective_scale_kg = 100.0;
  static constexpr double apoapsis_unit_m = 1000.0;
  static constexpr double dynamic_pressure_unit_pa = 1000.0;
  static constexpr double failure_penalty = 1.0e3;  // constraint value where nothing is known

  // Throws std::invalid_argument unless `s` is an ascent in parameter mode whose bounds allow
  // the launch constraint (eps_T1 lower bound ≤ max launch angle).
  explicit AscentProblem(scenario::Scenario s);

  std::size_t dimension() const override { return active_.size() + 1; }
  std::size_t n_eq() const override { return 1; }
  std::size_t n_ineq() const override;
  std::vector<double> lower() const override { return lower_; }
  std::vector<double> upper() const override { return upper_; }
  // The base of the finite-difference steps (gradients.hpp: h = sqrt(ε)·max(|x|, scale) forward,
  // cbrt(ε)·… central): the scenario's `scale` inflated by fd_noise_factor(), so that the step
  // balances truncation error against the propagation's own noise (relative tolerance of the
  // adaptive integrator, which changes its step sequence discontinuously with the parameters)
  // instead of against machine ε (Gill, Murray & Wright, Practical Optimization §8.6, with the
  // function accuracy ε_A = tolerance).
  std::vector<double> scale() const override { return scale_; }
  optimise::Evaluation evaluate(const double* x) const override;
  // Exact derivatives (mission/ascent_sensitivity.hpp) when optimiser.gradients is exact and the
  // scenario has them; gradient() declines (finite differences then) where the ascent does not
  // insert. The propagation of the last evaluate() is kept for a gradient() at the same x.
  bool has_gradient() const override { return exact_gradients_; }
  bool gradient(const double* x, optimise::Gradient& out) const override;
  std::unique_ptr<optimise::Problem> clone() const override { return std::make_unique<AscentProblem>(*this); }
  std::string name() const override { return "ascent " + s_.name; }

  const scenario::Scenario& scenario() const { return s_; }
  bool has_q_limit() const { return s_.target && s_.target->max_dynamic_pressure_pa.has_value(); }
  double fd_noise_factor() const { return noise_factor_; }

  // Names of the variables (active parameters, then insertion_reserve_kg) and of the
  // constraints (eq first, then ineq), for logs and tests.
  std::vector<std::string> variable_names() const;
  std::vector<std::string> constraint_names() const;
  // The active parameters, in seed order.
  const std::vector<scenario::AscentParameter>& active_parameters() const { return active_; }

  // The seed-order parameter values at x (fixed ones at their value) and the reserve.
  std::vector<double> parameters(const double* x) const;
  double reserve_kg(const double* x) const { return x[active_.size()]; }
  // x from a seed-order parameter vector and a reserve (values clipped to the bounds).
  std::vector<double> point(const std::vector<double>& params, double reserve_kg) const;
  // The nominal start: every parameter at its `value`, the reserve that exactly covers the
  // nominal insertion burn (a few propagations; 10 % of its upper bound if there is none).
  std::vector<double> nominal_point() const;

  // The ascent behind x (record_trajectory: with trajectory rows, for the result files).
  AscentEvaluation ascent(const double* x, bool record_trajectory) const;
  // The optimiser's view of an ascent evaluation at x.
  optimise::Evaluation evaluation_of(const double* x, const AscentEvaluation& ev) const;
  // The same constraints one by one, in the order of evaluation_of (eq, then ineq), each with
  // value, target, tolerance and unit; a non-finite value makes it unknown.
  std::vector<ConstraintRecord> constraint_records(const double* x, const AscentEvaluation& ev) const;

  // parameters.csv rows at x: every ascent parameter with their effective bounds and active
  // flags, then the reserve.
  std::vector<output::ParameterRow> parameter_rows(const double* x) const;

 private:
  // r̂·v just before the burn (ineq[4]). With exact gradients, at a located apoapsis, |r̂·v|:
  // there it is 0 up to the event location (±1e-13 m/s, mostly on the descending side) with a
  // derivative of 0, and a "violation" of 1e-13 with a zero gradient stalls SLSQP (docs/
  // formulation.md §9); finite differences keep the plain value (their paths depend on it).
  double radial_velocity(const AscentEvaluation& ev) const;
  // The last evaluation and its propagation record, for gradient() (a copy starts empty).
  struct TraceCache;
  struct TraceSlot {
    std::unique_ptr<TraceCache> p;
    TraceSlot();
    TraceSlot(const TraceSlot&);
    TraceSlot& operator=(const TraceSlot&);
    ~TraceSlot();
  };
  scenario::Scenario s_;
  std::vector<scenario::AscentParameter> active_;
  std::vector<double> lower_, upper_, scale_;
  double noise_factor_ = 1.0;
  bool exact_gradients_ = false;
  mutable TraceSlot cache_;
};

}  // namespace trajopt::mission
