#include "mission/ascent_problem.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <iterator>
#include <limits>
#include <stdexcept>

#include "core/constants.hpp"
#include "mission/ascent_from_scenario.hpp"
#include "mission/ascent_sensitivity.hpp"
#include "mission/fd_noise.hpp"
#include "scenario/load.hpp"

namespace trajopt::mission {
namespace {

// Names of the constraint records, in the order of the eq and ineq values.
const char* const constraint_record_names[] = {"coast_apoapsis_altitude", "insertion_propellant", "inclination_max",
                                               "inclination_min",         "launch_angle",         "insertion_radial_velocity",
                                               "max_dynamic_pressure", "max_acceleration", "min_altitude"};

}  // namespace

struct AscentProblem::TraceCache {
  std::vector<double> x;
  AscentEvaluation ev;
  integrators::Trace<ode::AscentSystem> trace;
};
AscentProblem::TraceSlot::TraceSlot() = default;
AscentProblem::TraceSlot::TraceSlot(const TraceSlot&) {}
AscentProblem::TraceSlot& AscentProblem::TraceSlot::operator=(const TraceSlot&) {
  p.reset();
  return *this;
}
AscentProblem::TraceSlot::~TraceSlot() = default;

double ConstraintRecord::violation() const {
  if (!known) return std::numeric_limits<double>::quiet_NaN();
  switch (relation) {
    case Relation::equal: return std::fabs(value - target);
    case Relation::at_most: return std::max(value - target, 0.0);
    case Relation::at_least: return std::max(target - value, 0.0);
  }
  return std::numeric_limits<double>::quiet_NaN();
}

const char* to_string(ConstraintRecord::Relation r) {
  switch (r) {
    case ConstraintRecord::Relation::equal: return "=";
    case ConstraintRecord::Relation::at_most: return "<=";
    case ConstraintRecord::Relation::at_least: return ">=";
  }
  return "?";
}

AscentProblem::AscentProblem(scenario::Scenario s) : s_(std::move(s)) {
  if (s_.kind != scenario::Kind::ascent || !s_.parameter_mode())
    throw std::invalid_argument("the optimisation problem needs an ascent scenario in parameter mode (ascent_parameters) "
                                "or in program mode (burns, guidance and a design section)");
  // The loader has checked the rest (scenario/load.cpp): two stages, a target, every parameter
  // with finite bounds, an active eps_T1's lower bound within the launch constraint.
  if (!s_.target) throw std::invalid_argument("the optimisation problem needs a target");
  if (s_.vehicle.stages.size() != 2) throw std::invalid_argument("parameter mode needs exactly 2 stages");
  if (s_.ascent_parameters.size() != scenario::ascent_parameter_count)
    throw std::invalid_argument("parameter mode needs every ascent parameter");
  const double max_tilt = s_.target->max_launch_angle_from_vertical_deg;

  noise_factor_ = mission::fd_noise_factor(s_.integrator, s_.optimiser.gradient);

  for (const scenario::Parameter& p : s_.ascent_parameters) {
    if (!p.active) continue;
    double lo = p.lower, hi = p.upper;
    if (p.id == scenario::AscentParameter::eps_T1) {
      if (lo > max_tilt)
        throw std::invalid_argument("ascent_parameters.eps_T1.lower exceeds target.max_launch_angle_from_vertical_deg");
      hi = std::min(hi, max_tilt);
    }
    if (!std::isfinite(lo) || !std::isfinite(hi))
      throw std::invalid_argument("ascent_parameters." + std::string(p.name()) + ": an active parameter needs finite bounds");
    active_.push_back(p.id);
    lower_.push_back(lo);
    upper_.push_back(hi);
    scale_.push_back(p.scale * noise_factor_);
  }
  // Reserve: [0, dry mass at insertion]; its typical magnitude a few kg.
  const double m_dry = dry_mass_at_insertion(s_);
  lower_.push_back(0.0);
  upper_.push_back(m_dry);
  scale_.push_back(m_dry * noise_factor_);
  const auto g = s_.optimiser.gradient;
  exact_gradients_ = (g == scenario::Gradient::automatic || g == scenario::Gradient::exact) && sensitivities_unavailable(s_).empty();
}

std::vector<std::string> AscentProblem::variable_names() const {
  std::vector<std::string> v;
  for (const scenario::AscentParameter k : active_) v.emplace_back(scenario::info(k).name);
  v.push_back(reserve_parameter_name);
  return v;
}

std::vector<std::string> AscentProblem::constraint_names() const {
  std::vector<std::string> n(std::begin(constraint_record_names), std::begin(constraint_record_names) + 6);
  const auto& t = *s_.target;
  if (t.max_dynamic_pressure_pa) n.emplace_back(constraint_record_names[6]);
  if (t.max_acceleration_mps2) n.emplace_back(constraint_record_names[7]);
  if (t.min_altitude_m) n.emplace_back(constraint_record_names[8]);
  return n;
}

std::size_t AscentProblem::n_ineq() const {
  const auto& t = *s_.target;
  return 5 + (t.max_dynamic_pressure_pa ? 1 : 0) + (t.max_acceleration_mps2 ? 1 : 0) + (t.min_altitude_m ? 1 : 0);
}

std::vector<double> AscentProblem::parameters(const double* x) const {
  std::vector<double> v = nominal_parameters(s_);
  for (std::size_t j = 0; j < active_.size(); ++j) v[scenario::index(active_[j])] = x[j];
  return v;
}

std::vector<double> AscentProblem::point(const std::vector<double>& params, double reserve) const {
  std::vector<double> x(dimension());
  for (std::size_t j = 0; j < active_.size(); ++j) x[j] = params[scenario::index(active_[j])];
  x.back() = reserve;
  for (std::size_t j = 0; j < x.size(); ++j) x[j] = std::clamp(x[j], lower_[j], upper_[j]);
  return x;
}

std::vector<double> AscentProblem::nominal_point() const {
  const std::vector<double> params = nominal_parameters(s_);
  double reserve = 0.1 * upper_.back();
  try {
    const AscentEvaluation ev = evaluate_ascent(s_, params, -1.0, false);
    if (ev.reached_insertion) reserve = ev.insertion_reserve_kg;
  } catch (const std::exception&) {
    // keep the default: the optimiser reports what is wrong with the nominal point
  }
  return point(params, reserve);
}

AscentEvaluation AscentProblem::ascent(const double* x, bool record_trajectory) const {
  return evaluate_ascent(s_, parameters(x), reserve_kg(x), record_trajectory);
}

std::vector<ConstraintRecord> AscentProblem::constraint_records(const double* x, const AscentEvaluation& ev) const {
  using R = ConstraintRecord::Relation;
  const std::vector<double> p = parameters(x);
  const auto& t = *s_.target;
  const double tol = s_.optimiser.constraint_tolerance, radius_km = s_.body.radius_m / apoapsis_unit_m;
  const double eps_t1 = p[scenario::index(scenario::AscentParameter::eps_T1)];
  const double i_target = p[scenario::index(scenario::AscentParameter::i)], di = ev.final_inclination_deg - i_target;
  const double max_tilt = t.max_launch_angle_from_vertical_deg;
  const bool known = ev.constraints_known();
  // The normalised values are exactly those the solver has always seen (rounding included).
  std::vector<ConstraintRecord> c{
      {"", R::equal, ev.coast_apoapsis_radius_m / apoapsis_unit_m - radius_km,
       ev.target_periapsis_radius_m / apoapsis_unit_m - radius_km, tol, "km",
       (ev.coast_apoapsis_radius_m - ev.target_periapsis_radius_m) / apoapsis_unit_m, known || ev.coast_apoapsis_radius_m > 0},
      {"", R::at_most, ev.insertion_propellant_kg, reserve_kg(x), tol, "kg", ev.insertion_propellant_kg - reserve_kg(x), known},
      {"", R::at_most, ev.final_inclination_deg, i_target + t.inclination_tolerance_deg, tol, "deg",
       di - t.inclination_tolerance_deg, known},
      {"", R::at_least, ev.final_inclination_deg, i_target - t.inclination_tolerance_deg, tol, "deg",
       -di - t.inclination_tolerance_deg, known},
      {"", R::at_most, eps_t1, max_tilt, tol, "deg", eps_t1 - max_tilt, true},
      {"", R::at_least, radial_velocity(ev), 0.0, tol, "m/s", -radial_velocity(ev), known}};
  for (auto& r : path_constraint_records(t, ev.path, tol, known)) c.push_back(std::move(r));
  const std::vector<std::string> names = constraint_names();
  for (std::size_t k = 0; k < c.size(); ++k) {
    if (c[k].name.empty()) c[k].name = names[k];
    c[k].known = c[k].known && std::isfinite(c[k].value) && std::isfinite(c[k].normalised);
    if (!c[k].known) c[k].normalised = failure_penalty;
  }
  return c;
}

optimise::Evaluation AscentProblem::evaluation_of(const double* x, const AscentEvaluation& ev) const {
  const double glom = ev.glom_kg;
  const std::vector<ConstraintRecord> c = constraint_records(x, ev);
  auto failure = [&](const std::string& why) {
    auto e = optimise::Evaluation::failure(why.empty() ? "no insertion" : why, glom / objective_scale_kg, n_eq(),
                                           n_ineq(), failure_penalty);
    // What is known stays informative: the coast apoapsis (when the final coast reached it,
    // or it was predicted) and the launch angle.
    if (ev.coast_apoapsis_radius_m > 0) e.eq[0] = c[0].normalised;
    e.ineq[3] = c[4].normalised;
    return e;
  };
  if (!ev.constraints_known()) return failure(ev.failure);
  optimise::Evaluation e;
  e.objective = glom / objective_scale_kg;
  e.eq = {c[0].normalised};
  for (std::size_t k = 1; k < c.size(); ++k) e.ineq.push_back(c[k].normalised);
  for (const auto& r : c)
    if (!r.known) return optimise::Evaluation::failure("non-finite constraint", e.objective, n_eq(), n_ineq(), failure_penalty);
  if (!std::isfinite(e.objective))
    return optimise::Evaluation::failure("non-finite objective", failure_penalty, n_eq(), n_ineq(), failure_penalty);
  // Predicted or continued values guide the solver towards the target; only a propagation that
  // reaches the apoapsis and inserts can be feasible (an unreachable target is infeasible by its
  // apoapsis miss alone, r_a ≥ 2·a > a(1 − e); a predicted one may not be).
  if (!ev.reached_insertion && optimise::constraint_violation(e) <= s_.optimiser.constraint_tolerance)
    return failure(ev.failure + "; the predicted apoapsis would be feasible but lies beyond propagation.max_time_s");
  return e;
}

optimise::Evaluation AscentProblem::evaluate(const double* x) const {
  try {
    if (exact_gradients_) {
      if (!cache_.p) cache_.p = std::make_unique<TraceCache>();
      TraceCache& c = *cache_.p;
      c.x.clear();  // valid again only once the evaluation is complete
      c.ev = evaluate_ascent_traced(s_, parameters(x), reserve_kg(x), false, c.trace);
      c.x.assign(x, x + dimension());
      return evaluation_of(x, c.ev);
    }
    const AscentEvaluation ev = ascent(x, false);
    return evaluation_of(x, ev);
  } catch (const std::exception& ex) {
    // e.g. an inconsistent phase structure rejected by the ODE for these parameter values
    return optimise::Evaluation::failure(std::string("evaluation threw: ") + ex.what(), failure_penalty, n_eq(), n_ineq(),
                                         failure_penalty);
  } catch (...) {
    return optimise::Evaluation::failure("evaluation threw an unknown exception", failure_penalty, n_eq(), n_ineq(),
                                         failure_penalty);
  }
}

double AscentProblem::radial_velocity(const AscentEvaluation& ev) const {
  const double v = ev.insertion_radial_velocity_mps;
  const bool at_apoapsis = ev.outcome.at_insertion() && !ev.outcome.descending;
  return exact_gradients_ && at_apoapsis ? std::abs(v) : v;
}

std::vector<ConstraintRecord> path_constraint_records(const scenario::Target& t, const ode::PathExtremaValues& v,
                                                      double tolerance, bool known) {
  using R = ConstraintRecord::Relation;
  std::vector<ConstraintRecord> c;
  if (t.max_dynamic_pressure_pa)
    c.push_back({"max_dynamic_pressure", R::at_most, v.max_dynamic_pressure_pa, *t.max_dynamic_pressure_pa,
                 tolerance * AscentProblem::dynamic_pressure_unit_pa, "Pa",
                 (v.max_dynamic_pressure_pa - *t.max_dynamic_pressure_pa) / AscentProblem::dynamic_pressure_unit_pa, known});
  if (t.max_acceleration_mps2)
    c.push_back({"max_acceleration", R::at_most, v.max_sensed_acceleration_mps2, *t.max_acceleration_mps2,
                 tolerance * acceleration_unit_mps2, "m/s^2",
                 (v.max_sensed_acceleration_mps2 - *t.max_acceleration_mps2) / acceleration_unit_mps2, known});
  if (t.min_altitude_m)
    c.push_back({"min_altitude", R::at_least, v.min_altitude_after_rise_m, *t.min_altitude_m,
                 tolerance * altitude_unit_m, "m", (*t.min_altitude_m - v.min_altitude_after_rise_m) / altitude_unit_m, known});
  for (auto& r : c) {
    r.known = r.known && std::isfinite(r.value) && std::isfinite(r.normalised);
    if (!r.known) r.normalised = AscentProblem::failure_penalty;
  }
  return c;
}

bool AscentProblem::gradient(const double* x, optimise::Gradient& out) const {
  if (!exact_gradients_) return false;
  try {
    if (!cache_.p || !std::equal(cache_.p->x.begin(), cache_.p->x.end(), x) || cache_.p->x.size() != dimension())
      evaluate(x);
    const TraceCache& c = *cache_.p;
    if (c.x.size() != dimension() || !evaluation_of(x, c.ev).ok) return false;
    const std::vector<double> p = parameters(x);
    const AscentSensitivities d = ascent_sensitivities(s_, p, reserve_kg(x), active_, c.ev, c.trace);
    if (!d.ok) return false;
    const std::size_t n = dimension(), m = n_constraints();
    if (m != 6) return false;  // the rows below
    const double radial_sign = radial_velocity(c.ev) == c.ev.insertion_radial_velocity_mps ? 1.0 : -1.0;
    out.objective.assign(n, 0.0);
    out.jacobian.assign(m * n, 0.0);
    for (std::size_t j = 0; j < n; ++j) {
      const bool is_reserve = j + 1 == n;
      const double di = !is_reserve && active_[j] == scenario::AscentParameter::i ? 1.0 : 0.0;       // d i_target
      const double de = !is_reserve && active_[j] == scenario::AscentParameter::eps_T1 ? 1.0 : 0.0;  // d eps_T1
      out.objective[j] = d.glom_kg[j] / objective_scale_kg;
      // rows in the order of evaluation_of: eq[0], then ineq[0..4]
      const double rows[] = {(d.coast_apoapsis_radius_m[j] - d.target_periapsis_radius_m[j]) / apoapsis_unit_m,
                             d.insertion_propellant_kg[j] - (is_reserve ? 1.0 : 0.0),
                             d.inclination_deg[j] - di,
                             di - d.inclination_deg[j],
                             de,
                             -radial_sign * d.insertion_radial_velocity_mps[j]};
      for (std::size_t r = 0; r < m; ++r) out.jacobian[r * n + j] = rows[r];
    }
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

std::vector<output::ParameterRow> AscentProblem::parameter_rows(const double* x) const {
  const std::vector<double> p = parameters(x);
  std::vector<output::ParameterRow> rows = mission::parameter_rows(s_, p, reserve_kg(x));
  for (std::size_t j = 0; j < active_.size(); ++j) {
    rows[scenario::index(active_[j])].lower = lower_[j];
    rows[scenario::index(active_[j])].upper = upper_[j];
  }
  rows.back().lower = lower_.back();
  rows.back().upper = upper_.back();
  rows.back().active = true;
  return rows;
}

}  // namespace trajopt::mission
