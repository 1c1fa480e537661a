#include "mission/program_problem.hpp"

#include <cmath>
#include <cstdio>
#include <exception>
#include <stdexcept>

#include "core/constants.hpp"
#include "mission/fd_noise.hpp"

namespace trajopt::mission {

std::vector<ElementGoal> element_goals(const scenario::ElementsTarget& t) {
  std::vector<ElementGoal> g;
  if (t.semi_major_axis_m) g.push_back({Element::semi_major_axis, *t.semi_major_axis_m});
  if (t.eccentricity) g.push_back({Element::eccentricity, *t.eccentricity});
  if (t.inclination_deg) g.push_back({Element::inclination, *t.inclination_deg});
  if (t.raan_deg) g.push_back({Element::raan, *t.raan_deg});
  if (t.arg_periapsis_deg) g.push_back({Element::arg_periapsis, *t.arg_periapsis_deg});
  return g;
}

const char* element_name(Element e) {
  switch (e) {
    case Element::semi_major_axis: return "semi_major_axis";
    case Element::eccentricity: return "eccentricity";
    case Element::inclination: return "inclination";
    case Element::raan: return "raan";
    case Element::arg_periapsis: return "arg_periapsis";
  }
  return "?";
}

const char* element_unit_name(Element e) {
  switch (e) {
    case Element::semi_major_axis: return "m";
    case Element::eccentricity: return "1";
    default: return "deg";
  }
}

double element_unit(Element e) {
  switch (e) {
    case Element::semi_major_axis: return 1000.0;
    case Element::eccentricity: return 1e-3;
    default: return 0.1;
  }
}

double element_value(Element e, const elements::KeplerElements& el, double near) {
  auto angle = [near](double rad) {
    const double deg = rad / constants::deg;
    return near + std::remainder(deg - near, 360.0);  // within 180° of near
  };
  switch (e) {
    case Element::semi_major_axis: return el.semi_major_axis_m;
    case Element::eccentricity: return el.eccentricity;
    case Element::inclination: return el.inclination_rad / constants::deg;
    case Element::raan: return angle(el.raan_rad);
    case Element::arg_periapsis: return angle(el.argument_of_periapsis_rad);
  }
  return std::nan("");
}

ProgramProblem::ProgramProblem(scenario::Scenario s) : s_(std::move(s)) {
  if (s_.kind != scenario::Kind::ascent || !s_.program_mode())
    throw std::invalid_argument("the optimisation problem needs an ascent scenario in parameter mode (ascent_parameters) "
                                "or in program mode (burns, guidance and a design section)");
  if (s_.target && s_.target->elements) goals_ = element_goals(*s_.target->elements);
  if (s_.target) num_path_limits_ = path_constraint_records(*s_.target, {}, 0.0, false).size();
  const double noise = fd_noise_factor(s_.integrator, s_.optimiser.gradient);
  for (const auto& v : s_.design->variables) {
    lower_.push_back(v.lower);
    upper_.push_back(v.upper);
    scale_.push_back(v.scale * noise);
  }
  const auto& st = s_.vehicle.stages;
  m_ref_ = s_.vehicle.payload_kg + (st.empty() ? 0.0 : st.back().inert_kg);
  if (!(m_ref_ > 0)) m_ref_ = 1.0;
}

// The maximised objectives are negated.
static bool maximised(scenario::Objective o) {
  return o == scenario::Objective::max_final_mass || o == scenario::Objective::max_payload;
}

double ProgramProblem::objective_kg(double f) const { return maximised(s_.design->objective) ? -f * m_ref_ : f * m_ref_; }

const char* ProgramProblem::objective_label() const {
  switch (s_.design->objective) {
    case scenario::Objective::max_final_mass: return "final_mass";
    case scenario::Objective::min_propellant: return "propellant";
    case scenario::Objective::min_glom: return "GLOM";
    case scenario::Objective::max_payload: return "payload";
  }
  return "objective";
}

std::string ProgramProblem::objective_unit() const {
  char m[32];
  std::snprintf(m, sizeof m, "%.10g", m_ref_);
  return std::string(objective_label()) + " / " + m + " kg" +
         (maximised(s_.design->objective) ? ", negated" : "");
}

std::vector<double> ProgramProblem::nominal_point() const {
  std::vector<double> x;
  for (const auto& v : s_.design->variables) x.push_back(v.value);
  return x;
}

std::vector<ConstraintRecord> ProgramProblem::constraint_records(const ProgramEvaluation& ev) const {
  using R = ConstraintRecord::Relation;
  const double tol = s_.optimiser.constraint_tolerance;
  std::vector<ConstraintRecord> c;
  for (const auto& g : goals_) {
    const double unit = element_unit(g.element);
    const bool known = ev.propagated && ev.bound;
    const double value = known ? element_value(g.element, ev.elements, g.target.value) : std::nan("");
    const double d = value - g.target.value;
    const std::string n = element_name(g.element);
    c.push_back({n + "_max", R::at_most, value, g.target.value + g.target.tolerance, tol * unit, element_unit_name(g.element),
                 (d - g.target.tolerance) / unit, known});
    c.push_back({n + "_min", R::at_least, value, g.target.value - g.target.tolerance, tol * unit, element_unit_name(g.element),
                 (-d - g.target.tolerance) / unit, known});
  }
  for (auto& r : c) {
    r.known = r.known && std::isfinite(r.value) && std::isfinite(r.normalised);
    if (!r.known) r.normalised = failure_penalty;
  }
  if (s_.target)
    for (auto& r : path_constraint_records(*s_.target, ev.path, tol, ev.propagated)) c.push_back(std::move(r));
  return c;
}

optimise::Evaluation ProgramProblem::evaluation_of(const ProgramEvaluation& ev) const {
  double f = failure_penalty;
  if (ev.propagated) {
    switch (s_.design->objective) {
      case scenario::Objective::max_final_mass: f = -ev.final_mass_kg / m_ref_; break;
      case scenario::Objective::min_propellant: f = ev.propellant_kg() / m_ref_; break;
      case scenario::Objective::min_glom: f = ev.glom_kg / m_ref_; break;
      case scenario::Objective::max_payload: f = -ev.payload_kg / m_ref_; break;
    }
  }
  if (!ev.propagated || !ev.bound || !std::isfinite(f))
    return optimise::Evaluation::failure(ev.failure.empty() ? "non-finite objective" : ev.failure,
                                         std::isfinite(f) ? f : failure_penalty, 0, n_ineq(), failure_penalty);
  optimise::Evaluation e;
  e.objective = f;
  for (const auto& r : constraint_records(ev)) {
    if (!r.known) return optimise::Evaluation::failure("non-finite constraint " + r.name, f, 0, n_ineq(), failure_penalty);
    e.ineq.push_back(r.normalised);
  }
  return e;
}

optimise::Evaluation ProgramProblem::evaluate(const double* x) const {
  try {
    return evaluation_of(program(x, false));
  } catch (const std::exception& ex) {
    return optimise::Evaluation::failure(std::string("evaluation threw: ") + ex.what(), failure_penalty, 0, n_ineq(),
                                         failure_penalty);
  } catch (...) {
    return optimise::Evaluation::failure("evaluation threw an unknown exception", failure_penalty, 0, n_ineq(),
                                         failure_penalty);
  }
}

std::vector<output::ParameterRow> ProgramProblem::parameter_rows(const double* x) const {
  std::vector<output::ParameterRow> rows;
  const auto& vars = s_.design->variables;
  for (std::size_t i = 0; i < vars.size(); ++i)
    rows.push_back({vars[i].name, x[i], vars[i].lower, vars[i].upper, scenario::binding_unit(vars[i].target), true});
  return rows;
}

}  // namespace trajopt::mission
