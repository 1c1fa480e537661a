#pragma once
// The widest vector instruction set this CPU and OS offer, for the few hot functions compiled
// in several variants (the dual-number RK step of integrators/sensitivity.hpp). The project is
// built for baseline x86-64; a variant is the same source compiled with a target attribute,
// chosen at run time. The build has no floating-point contraction (-ffp-contract=off), so every
// variant gives the same bits (docs/performance.md §9).
#include <optional>
#include <string_view>

namespace trajopt {

enum class VectorIsa { baseline, avx2, avx512 };

std::string_view to_string(VectorIsa isa);

// What the hot functions use: the detected set, or the one forced for tests and benchmarks.
VectorIsa vector_isa();
// The detected set (never more than the CPU supports).
VectorIsa detected_vector_isa();
// Force a set (nullopt: back to the detected one). A set above the detected one is refused.
bool force_vector_isa(std::optional<VectorIsa> isa);

}  // namespace trajopt

// The attributes of the variants (empty where the compiler or the target has none).
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define TRAJOPT_HAVE_ISA_VARIANTS 1
#define TRAJOPT_TARGET_AVX2 __attribute__((target("avx2")))
#define TRAJOPT_TARGET_AVX512 __attribute__((target("avx512f,avx512dq,avx512vl")))
#else
#define TRAJOPT_HAVE_ISA_VARIANTS 0
#endif
