#include "collocation/problem.hpp"

#include <stdexcept>

#include <fmt/format.h>

namespace trajopt::collocation {

void Problem::validate() const {
  auto fail = [](const std::string& m) { throw std::invalid_argument("collocation problem: " + m); };
  const auto n = static_cast<std::size_t>(states), nu = static_cast<std::size_t>(controls);
  if (states < 1 || controls < 0) fail("needs states");
  if (phases.empty()) fail("needs a phase");
  if (times.size() != phases.size() + 1) fail("needs one boundary time more than phases");
  if (jumps.size() + 1 != phases.size()) fail("needs one jump per phase boundary");
  for (const auto& j : jumps)
    if (j.size() != n) fail("jump of the wrong size");
  if (initial_state.size() != n || objective_weights.size() != n || state_scale.size() != n ||
      control_scale.size() != nu)
    fail("initial state, objective weights or scales of the wrong size");
  for (std::size_t b = 0; b + 1 < times.size(); ++b)
    if (!times[b].free && !times[b + 1].free && !(times[b + 1].value > times[b].value))
      fail(fmt::format("phase {} has no positive duration", b));
  for (const auto& t : times)
    if (t.free && !(t.lower <= t.value && t.value <= t.upper)) fail("free time outside its bounds");
  for (const auto& p : phases) {
    if (!p.dynamics || p.dynamics->states() != states || p.dynamics->controls() != controls)
      fail("phase '" + p.name + "': dynamics of the wrong dimensions");
    if (p.state_lower.size() != n || p.state_upper.size() != n || p.control_lower.size() != nu ||
        p.control_upper.size() != nu)
      fail("phase '" + p.name + "': bounds of the wrong size");
    if (!p.controls_held.empty() && p.controls_held.size() != nu) fail("phase '" + p.name + "': held controls of the wrong size");
    if (p.mesh.intervals() < 1) fail("phase '" + p.name + "': empty mesh");
  }
}

}  // namespace trajopt::collocation
