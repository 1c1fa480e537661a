#pragma once
// A program-mode ascent as an optimise::Problem (docs/formulation.md "Program mode").
//
// Variables x: the scenario's design variables, in order, within their bounds.
// Every evaluation is one propagation of the explicit scenario with x applied
// (program_evaluation.hpp) and returns, normalised to O(1):
//   objective  max_final_mass: −m_f / m_ref;  min_propellant: (m_0 − m_f) / m_ref;
//              min_glom: m_0 / m_ref; max_payload: −P / m_ref (P what the fixed m_0 leaves,
//              ProgramEvaluation::payload_kg), with m_ref = payload + last stage's inert mass (the mass
//              left at cutoff with no propellant; the lift-off mass when that is 0)
//   ineq       for each element of target.elements, two rows
//              (d − tol)/unit ≤ 0 and (−d − tol)/unit ≤ 0,  d = achieved − target
//              (angles: d wrapped to (−180°, 180°]); unit 1 km for a, 10⁻³ for e, 0.1° for
//              angles (element_unit)
//              then the path limits of the target (path_constraint_records: max q, max sensed
//              acceleration, min altitude after the vertical rise), each only where set
// No equality constraints. A point whose propagation fails, ends early (impact) or ends on an
// unbound orbit is Evaluation::failure with its reason; evaluate() never throws.
#include <memory>
#include <string>
#include <vector>

#include "mission/ascent_problem.hpp"
#include "mission/program_evaluation.hpp"
#include "optimise/problem.hpp"
#include "output/result_tables.hpp"
#include "scenario/scenario.hpp"

namespace trajopt::mission {

// The targeted elements in a fixed order.
enum class Element { semi_major_axis, eccentricity, inclination, raan, arg_periapsis };
struct ElementGoal {
  Element element;
  scenario::ElementTarget target;
};
std::vector<ElementGoal> element_goals(const scenario::ElementsTarget& t);
const char* element_name(Element e);  // semi_major_axis, eccentricity, inclination, raan, arg_periapsis
const char* element_unit_name(Element e);  // m, 1, deg
double element_unit(Element e);  // normalisation unit in element_unit_name
// The achieved value of an element of `el` (m, 1, deg), angles shifted by whole turns to lie
// within 180° of `near` (so RAAN −90.2° is 269.8° next to a target of 269.8°).
double element_value(Element e, const elements::KeplerElements& el, double near);

class ProgramProblem final : public optimise::Problem {
 public:
  static constexpr double failure_penalty = 1.0e3;

  // Throws std::invalid_argument unless s is an ascent in program mode (the loader has checked
  // everything else).
  explicit ProgramProblem(scenario::Scenario s);

  std::size_t dimension() const override { return s_.design->variables.size(); }
  std::size_t n_eq() const override { return 0; }
  std::size_t n_ineq() const override { return 2 * goals_.size() + num_path_limits_; }
  std::vector<double> lower() const override { return lower_; }
  std::vector<double> upper() const override { return upper_; }
  std::vector<double> scale() const override { return scale_; }
  optimise::Evaluation evaluate(const double* x) const override;
  std::unique_ptr<optimise::Problem> clone() const override { return std::make_unique<ProgramProblem>(*this); }
  std::string name() const override { return "program " + s_.name; }

  const scenario::Scenario& scenario() const { return s_; }
  double mass_reference_kg() const { return m_ref_; }
  // Objective value → kg (the objective's own mass: final mass, propellant or GLOM).
  double objective_kg(double objective) const;
  const char* objective_label() const;  // final_mass | propellant | GLOM | payload
  std::string objective_unit() const;    // summary.csv: e.g. "final_mass / 6644 kg, negated"

  std::vector<double> nominal_point() const;  // every variable at its value
  ProgramEvaluation program(const double* x, bool record_trajectory) const { return evaluate_program(s_, x, record_trajectory); }
  optimise::Evaluation evaluation_of(const ProgramEvaluation& ev) const;
  std::vector<ConstraintRecord> constraint_records(const ProgramEvaluation& ev) const;
  std::vector<output::ParameterRow> parameter_rows(const double* x) const;

 private:
  scenario::Scenario s_;
  std::vector<ElementGoal> goals_;
  std::vector<double> lower_, upper_, scale_;
  double m_ref_ = 1.0;
  std::size_t num_path_limits_ = 0;
};

}  // namespace trajopt::mission
