#include "core/vector_isa.hpp"

#include <atomic>

namespace trajopt {
namespace {

VectorIsa detect() {
#if TRAJOPT_HAVE_ISA_VARIANTS
  // __builtin_cpu_supports also checks that the OS saves the wider registers (XCR0).
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl"))
    return VectorIsa::avx512;
  if (__builtin_cpu_supports("avx2")) return VectorIsa::avx2;
#endif
  return VectorIsa::baseline;
}

constexpr int none = -1;
std::atomic<int> forced{none};

}  // namespace

std::string_view to_string(VectorIsa isa) {
  switch (isa) {
    case VectorIsa::baseline: return "baseline";
    case VectorIsa::avx2: return "avx2";
    case VectorIsa::avx512: return "avx512";
  }
  return "?";
}

VectorIsa detected_vector_isa() {
  static const VectorIsa isa = detect();
  return isa;
}

VectorIsa vector_isa() {
  const int f = forced.load(std::memory_order_relaxed);
  return f == none ? detected_vector_isa() : static_cast<VectorIsa>(f);
}

bool force_vector_isa(std::optional<VectorIsa> isa) {
  if (isa && static_cast<int>(*isa) > static_cast<int>(detected_vector_isa())) return false;
  forced.store(isa ? static_cast<int>(*isa) : none, std::memory_order_relaxed);
  return true;
}

}  // namespace trajopt
