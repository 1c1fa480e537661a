#include "mission/tsi_warmup.hpp"

#include <chrono>

#include "integrators/taylor/compiled_kernel.hpp"
#include "mission/ascent_evaluation.hpp"
#include "mission/ascent_from_scenario.hpp"
#include "mission/propagation_run.hpp"
#include "mission/systems.hpp"

namespace trajopt::mission {

KernelWarmup kernels_compiled_so_far() {
  const auto st = taylor::kernel_compile_stats();
  return {st.compiled, st.seconds, 0.0, st.seconds};
}

KernelWarmup warm_up_tsi_kernels(const scenario::Scenario& s) {
  if (s.integrator.method != scenario::Method::tsi || !s.integrator.tsi_compile) {
    KernelWarmup none;
    none.total_compile_s = kernels_compiled_so_far().compile_s;
    return none;
  }
  const KernelWarmup before = kernels_compiled_so_far();
  const auto w0 = std::chrono::steady_clock::now();
  {
    // the interpreter expands while the kernels compile in parallel (their results are not used)
    const taylor::DeferredKernelCompilation deferred;
    if (s.kind == scenario::Kind::ascent && s.parameter_mode()) {
      (void)evaluate_ascent(s, nominal_parameters(s), 0.0, false, nullptr);
    } else {
      visit_system(s, [&](const auto& sys, const auto& x0, double t_end) {
        (void)run_propagation(sys, s.integrator, 0.0, x0, t_end, 0.0, false);
      });
    }
  }
  KernelWarmup w = kernels_compiled_so_far();
  w.total_compile_s = w.compile_s;
  w.compiled -= before.compiled;
  w.compile_s -= before.compile_s;
  w.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  return w;
}

}  // namespace trajopt::mission
