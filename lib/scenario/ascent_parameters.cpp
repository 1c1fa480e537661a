#include "scenario/ascent_parameters.hpp"

#include <cmath>

namespace trajopt::scenario {
namespace {

std::string_view default_text(ParameterDefault d) {
  switch (d) {
    case ParameterDefault::required: return "— (required)";
    case ParameterDefault::zero: return "0";
    case ParameterDefault::stage1_thrust: return "stage-1 `thrust_n`";
    case ParameterDefault::stage2_thrust: return "stage-2 `thrust_n`";
    case ParameterDefault::target_semi_major_axis: return "target (R + (h_p + h_a)/2)";
    case ParameterDefault::target_eccentricity: return "target ((r_a − r_p)/(r_a + r_p))";
    case ParameterDefault::target_inclination: return "target inclination";
  }
  return "";
}

}  // namespace

std::optional<AscentParameter> ascent_parameter_named(std::string_view name) {
  for (const auto& p : ascent_parameter_table)
    if (p.name == name) return p.id;
  return std::nullopt;
}

std::string domain_rule(ParameterDomain d, const std::string& radius) {
  switch (d) {
    case ParameterDomain::time: return "must be >= 0 (a time)";
    case ParameterDomain::thrust: return "must be >= 0 (a thrust)";
    case ParameterDomain::angle: return "";
    case ParameterDomain::inclination: return "must be in [0, 180] (the inclination of the target orbit)";
    case ParameterDomain::eccentricity: return "must be in [0, 1) (the eccentricity of the target orbit)";
    case ParameterDomain::semi_major_axis:
      return "must be > " + radius + " (the semi-major axis of the target orbit)";
  }
  return "";
}

bool in_domain(ParameterDomain d, double x, double body_radius_m) {
  switch (d) {
    case ParameterDomain::time:
    case ParameterDomain::thrust: return x >= 0;
    case ParameterDomain::angle: return std::isfinite(x);
    case ParameterDomain::inclination: return x >= 0 && x <= 180;
    case ParameterDomain::eccentricity: return x >= 0 && x < 1;
    case ParameterDomain::semi_major_axis: return x > body_radius_m;
  }
  return false;
}

std::string ascent_parameters_schema_table() {
  std::string t =
      "| name | unit | default value (fixed) | domain (value, lower, upper) | meaning |\n"
      "|---|---|---|---|---|\n";
  for (const auto& p : ascent_parameter_table) {
    std::string rule = domain_rule(p.domain, "`body.radius_m`");
    if (rule.empty()) rule = "any";
    t += "| `" + std::string(p.name) + "` | " + std::string(p.unit) + " | " + std::string(default_text(p.fallback)) +
         " | " + rule + " | " + std::string(p.meaning) + " |\n";
  }
  return t;
}

}  // namespace trajopt::scenario
