#include "parameters_file.hpp"

#include <fmt/format.h>

#include <cmath>
#include <map>
#include <optional>
#include <stdexcept>

#include "mission/ascent_evaluation.hpp"
#include "output/csv.hpp"
#include "scenario/text_file.hpp"

namespace trajopt::app {

std::vector<ParameterValue> read_parameters_file(const std::string& path) {
  std::string text;
  try {
    text = scenario::read_text_file(path);
  } catch (const scenario::FileReadError& e) {
    throw std::runtime_error(fmt::format("{}: {}", path, e.unopenable() ? "cannot read" : e.what()));
  }
  output::CsvDocument doc;
  try {
    doc = output::parse_csv(text);
  } catch (const std::exception& e) {
    throw std::runtime_error(fmt::format("{}:{}", path, e.what()));
  }
  const std::vector<std::string> full{"name", "value", "lower", "upper", "unit", "active"};
  const std::vector<std::string> plain{"name", "value"};
  std::vector<std::pair<std::vector<std::string>, std::size_t>> rows;  // cells, line
  if (doc.header == full || doc.header == plain) {
    for (std::size_t i = 0; i < doc.rows.size(); ++i) rows.emplace_back(doc.rows[i], i + 2);
  } else if (doc.header.size() == 2) {  // a plain file without header: the first line is a row
    rows.emplace_back(doc.header, 1);
    for (std::size_t i = 0; i < doc.rows.size(); ++i) rows.emplace_back(doc.rows[i], i + 2);
  } else {
    throw std::runtime_error(fmt::format(
        "{}:1: expected the columns name,value,lower,upper,unit,active (parameters.csv) or name,value", path));
  }
  std::vector<ParameterValue> out;
  std::map<std::string, std::size_t> first_line;
  for (const auto& [cells, line] : rows) {
    const std::string& name = cells[0];
    const std::optional<double> number = output::parse_number(cells[1]);
    if (!number || !std::isfinite(*number))
      throw std::runtime_error(fmt::format("{}:{}: {}: value '{}' is not a finite number", path, line, name, cells[1]));
    if (const auto [it, fresh] = first_line.emplace(name, line); !fresh)
      throw std::runtime_error(fmt::format("{}:{}: {}: listed twice (first at line {})", path, line, name, it->second));
    out.push_back({name, *number, line});
  }
  return out;
}

void apply_parameter_values(const scenario::Scenario& s, const std::vector<ParameterValue>& rows,
                            const std::string& path, std::vector<double>& values, double& reserve) {
  for (const auto& row : rows) {
    if (row.name == mission::reserve_parameter_name) {
      if (!(row.value >= 0.0))
        throw std::runtime_error(fmt::format("{}:{}: {}: must be >= 0, found {}", path, row.line, row.name, row.value));
      reserve = row.value;
      continue;
    }
    const std::optional<scenario::AscentParameter> id = scenario::ascent_parameter_named(row.name);
    if (!id)
      throw std::runtime_error(fmt::format("{}:{}: unknown parameter '{}' (expected one of the scenario's "
                                           "ascent_parameters or {})",
                                           path, row.line, row.name, mission::reserve_parameter_name));
    // An active parameter must lie in the scenario's design space (a fixed one may be set freely).
    const scenario::Parameter* p = s.parameter(*id);
    if (p && p->active && !(row.value >= p->lower && row.value <= p->upper))
      throw std::runtime_error(fmt::format("{}:{}: {}: {} is outside the scenario's bounds [{}, {}] "
                                           "(ascent_parameters.{}.lower/upper)",
                                           path, row.line, row.name, row.value, p->lower, p->upper, row.name));
    values[scenario::index(*id)] = row.value;
  }
}

}  // namespace trajopt::app
