#pragma once
// Compiled TSI kernels (integrator.tsi_compile) are built by the system compiler the first time
// a tape structure is met, which can take minutes on a cold cache. Compiling them inside a
// timed run would make its result depend on the state of that cache (an optimisation with a
// wall-time budget stops earlier), so commands compile them first: one untimed propagation of
// the scenario's nominal point (interpreted) meets the modes of the nominal trajectory, whose
// kernels compile in parallel meanwhile (taylor::defer_kernel_compilation); it returns when all
// are built. Modes that only other points meet are compiled when first met (counted apart).
#include <cstdint>

#include "scenario/scenario.hpp"

namespace trajopt::mission {

struct KernelWarmup {
  std::int64_t compiled = 0;  // kernels compiled (not found in the cache)
  double compile_s = 0.0;     // wall time the compiler took for them
  double wall_s = 0.0;        // wall time of the whole warm-up propagation
  double total_compile_s = 0.0;  // compile time of the process when the warm-up ended
};

// Without compiled TSI kernels: no propagation, nothing compiled (total_compile_s as it is).
KernelWarmup warm_up_tsi_kernels(const scenario::Scenario& s);

// Kernels compiled and compile time since the process started (taylor::kernel_compile_stats).
KernelWarmup kernels_compiled_so_far();

}  // namespace trajopt::mission
