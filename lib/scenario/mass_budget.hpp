#pragma once
// The lift-off mass budget of an explicit-mode vehicle (docs/model.md §6): what the payload,
// the element groups and the stages take of it, given the propellant each stage's burns use.
// The loader checks vehicle.initial_mass_kg against it with file and line; the mission layer
// builds the ODE's masses from the same sums.
#include <cstddef>
#include <vector>

#include "scenario/scenario.hpp"

namespace trajopt::scenario {

struct MassBudget {
  // Payload, element groups (casings and their propellant) and every stage's inert mass, with
  // its inert_per_propellant share of the propellant it loads (propellant_kg, else what its
  // burns use) [kg].
  double fixed_kg = 0;
  double loaded_kg = 0;       // Σ propellant_kg of the stages that give it
  double burns_need_kg = 0;   // Σ burned propellant of the stages without propellant_kg
  std::vector<double> stage_inert_kg;  // per stage, with its share
  // The lift-off mass when vehicle.initial_mass_kg does not fix it.
  double liftoff_kg() const { return fixed_kg + loaded_kg + burns_need_kg; }
};

// burned_kg: per stage, the propellant its burns use.
inline MassBudget mass_budget(const Vehicle& v, const std::vector<double>& burned_kg) {
  MassBudget b;
  b.fixed_kg = v.payload_kg;
  for (const auto& st : v.stages)
    for (const auto& g : st.element_groups) b.fixed_kg += g.count * (g.inert_kg + g.propellant_kg);
  for (std::size_t i = 0; i < v.stages.size(); ++i) {
    const Stage& st = v.stages[i];
    const double burned = i < burned_kg.size() ? burned_kg[i] : 0.0;
    b.stage_inert_kg.push_back(st.inert_with(st.propellant_kg ? *st.propellant_kg : burned));
    b.fixed_kg += b.stage_inert_kg.back();
    if (st.propellant_kg)
      b.loaded_kg += *st.propellant_kg;
    else
      b.burns_need_kg += burned;
  }
  return b;
}

}  // namespace trajopt::scenario
