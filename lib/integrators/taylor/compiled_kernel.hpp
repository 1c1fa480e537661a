#pragma once
// Compiled Taylor kernels (optional, integrator.tsi_compile): the program of one TaylorTape at
// one order written out as straight-line C++ (TaylorTape::kernel_source), compiled once by the
// system C++ compiler into a shared object and loaded with dlopen — what heyoka does with LLVM,
// here with the compiler every build machine has. Every coefficient then sits at a constant
// address and no instruction is dispatched (cost: docs/performance.md §5). Compiled with -Os
// (kKernelFlags): GCC's -O2 scheduling of these long straight-line functions is slower to run
// and to compile.
//
// The kernel does the very arithmetic of the interpreter (TaylorTape::run_pass: the same terms
// in the same order and lanes, the same reciprocals, the same degree bounds), so its
// coefficients are the interpreter's bit for bit (tests/taylor/compiled_kernel_test.cpp). Where
// the interpreter would take a special path at order 0 — a zero divisor, a square root of 0
// (one-sided series) or of a negative number, a zero power base, a non-finite value — the kernel
// returns 1 and the interpreter expands instead.
//
// ABI: int trajopt_taylor_kernel(double* coef, const double* q): coef is the tape's coefficient
// array (node-major, K + 1 per node) with t, the states' order 0 and the constants set; q holds
// four constants per instruction (its own and those of up to three fused unary operations), so
// one kernel serves every tape of the same structure whatever its folded constants.
//
// Cache: the shared objects are kept by a 64-bit hash of their source in TRAJOPT_KERNEL_CACHE,
// else $XDG_CACHE_HOME/trajopt/kernels, else $HOME/.cache/trajopt/kernels (created on demand);
// the compiler is TRAJOPT_CXX, else c++. A kernel is compiled once per machine, written under a
// temporary name and renamed (concurrent processes are safe), loaded once per process.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace trajopt::taylor {

using KernelFn = int (*)(double* coef, const double* q);

// The kernel for `source` (TaylorTape::kernel_source), compiled and loaded if need be; nullptr
// with a message in `error` if that fails (no compiler, compiler error, dlopen error).
// Thread-safe.
KernelFn load_kernel(const std::string& source, std::string& error);

// The kernel of the tape structure `key` (TaylorTape::kernel_key: operations, arguments, degree
// bounds, order), from `source()` through load_kernel the first time the process meets that
// structure, then from memory — so that a tape rebuilt with the same structure (an optimiser's
// next propagation) neither regenerates nor hashes its source. Thread-safe.
// With `pending` given and compilation deferred (defer_kernel_compilation), a structure not yet
// loaded is compiled in the background instead: nullptr, *pending = true, until it is loaded;
// a background failure is returned (in `error`) by the next call for that structure.
KernelFn kernel_for(const std::vector<std::int64_t>& key, const std::function<std::string()>& source, std::string& error,
                    bool* pending = nullptr);

// on: kernel_for compiles the kernels it is asked for in the background, as many compilers at a
// time as the machine has hardware threads (a warm-up that meets every mode once, then waits);
// off: waits for every background compilation to end, then compiles on demand again.
void defer_kernel_compilation(bool on);
// defer_kernel_compilation(true) for its lifetime (waits for the compilations when it ends, also
// when an exception leaves the scope).
struct DeferredKernelCompilation {
  DeferredKernelCompilation() { defer_kernel_compilation(true); }
  ~DeferredKernelCompilation() { defer_kernel_compilation(false); }
  DeferredKernelCompilation(const DeferredKernelCompilation&) = delete;
  DeferredKernelCompilation& operator=(const DeferredKernelCompilation&) = delete;
};

// The cache directory load_kernel uses (see above).
std::string kernel_cache_dir();

// The compiler flags (chosen by measurement: docs/performance.md §5). Dead-store elimination is
// off: in these long straight-line functions it took a third of the compile time and removes
// nothing (every coefficient stored is read later); it changes no arithmetic.
inline constexpr const char* kKernelFlags = "-Os -fno-dse -fno-tree-dse -fPIC -shared -fno-math-errno -ffp-contract=off";

// Kernels this process has compiled (not found in the cache) and the wall time during which a
// compiler ran [s] (parallel compilers counted once), since the start. Thread-safe.
struct KernelCompileStats {
  std::int64_t compiled = 0;
  double seconds = 0.0;
};
KernelCompileStats kernel_compile_stats();

}  // namespace trajopt::taylor
