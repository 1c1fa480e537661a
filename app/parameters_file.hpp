#pragma once
// `propagate --params FILE`: parameter values to propagate instead of the scenario's. FILE is a
// parameters.csv as run/propagate write it (name,value,lower,upper,unit,active: only name and
// value are used) or a plain two-column `name,value` file (header line `name,value` optional).
#include <cstddef>
#include <string>
#include <vector>

#include "scenario/scenario.hpp"

namespace trajopt::app {

struct ParameterValue {
  std::string name;
  double value = 0;
  std::size_t line = 0;  // in the file
};

// Throws std::runtime_error "FILE:LINE: [NAME: ]message" on anything malformed: not a regular
// file or too large, wrong columns, a value that is not a finite number, a name listed twice.
std::vector<ParameterValue> read_parameters_file(const std::string& path);

// Overwrites `values` (seed order) and `reserve` from `rows`; parameters without a row keep
// their value. Throws std::runtime_error naming the file, line and parameter for an unknown name,
// an active parameter outside the scenario's bounds, or a negative reserve.
void apply_parameter_values(const scenario::Scenario& s, const std::vector<ParameterValue>& rows,
                            const std::string& path, std::vector<double>& values, double& reserve);

}  // namespace trajopt::app
