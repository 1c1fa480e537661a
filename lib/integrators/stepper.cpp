#include "integrators/stepper.hpp"

namespace trajopt::integrators {

std::string_view to_string(StepStatus s) {
  switch (s) {
    case StepStatus::ok: return "ok";
    case StepStatus::step_underflow: return "step_underflow";
    case StepStatus::non_finite: return "non_finite";
    case StepStatus::max_steps: return "max_steps";
  }
  return "unknown";
}

}  // namespace trajopt::integrators
