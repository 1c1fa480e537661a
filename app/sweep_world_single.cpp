// The default build: a sweep is one process (its cases still run in parallel, --jobs).
#include "sweep_world.hpp"

namespace trajopt::app {

std::unique_ptr<SweepWorld> make_sweep_world() { return std::make_unique<SweepWorld>(); }

}  // namespace trajopt::app
