#include "integrators/taylor/compiled_kernel.hpp"

#include <dlfcn.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <chrono>
#include <mutex>
#include <set>
#include <thread>
#include <condition_variable>
#include <atomic>
#include <algorithm>
#include <sstream>

#include "integrators/taylor/taylor_tape.hpp"

namespace trajopt::taylor {

namespace {

// Writes the kernel body; mirrors TaylorTape::run_pass_at term for term (see the header).
class KernelWriter {
 public:
  KernelWriter(std::size_t stride, std::ostringstream& out, int max_unrolled) : S_(stride), o_(out), max_unrolled_(max_unrolled) {}
  // coefficient k of node n
  std::string c(std::int32_t n, int k) const { return "c[" + std::to_string(static_cast<std::size_t>(n) * S_ + static_cast<std::size_t>(k)) + "]"; }
  static std::string num(double v) {
    char b[40];
    std::snprintf(b, sizeof b, "%.17g", v);
    std::string s = b;
    if (s.find_first_of(".en") == std::string::npos) s += ".0";
    return s;
  }
  // coefficient `idx` (a C++ index expression) of node n
  std::string c(std::int32_t n, const std::string& idx) const {
    return "c[" + std::to_string(static_cast<std::size_t>(n) * S_) + " + " + idx + "]";
  }
  // Σ_{j=lo..hi} term(j) in kSumLanes lanes, as the interpreter's lane_sum (taylor_tape.cpp):
  // lane r sums the terms j = lo + r, lo + r + kSumLanes, … in increasing j, starting from its
  // first term; the lanes are combined pairwise. Emits the lanes into p0…, returns
  // the combined expression ("" for an empty sum). One statement per term for sums of at most
  // max_unrolled terms, else a loop with constant bounds; term(j) gets j as an index expression.
  template <class Term>
  std::string lanes(int lo, int hi, Term&& term) {
    const int n = hi - lo + 1;
    if (n <= 0) return "";
    terms_ += n;
    const int m = std::min(kSumLanes, n);
    auto p = [](int r) { return "p" + std::to_string(r); };
    for (int r = 0; r < m; ++r) o_ << "  " << p(r) << " = " << term(std::to_string(lo + r)) << ";\n";
    int j = lo + m;
    if (n > max_unrolled_ && n >= 3 * kSumLanes) {
      const int rounds = (n / kSumLanes) - 1;  // full rounds after the first
      const int end = lo + kSumLanes * (rounds + 1);
      o_ << "  for (int j = " << j << "; j < " << end << "; j += " << kSumLanes << ") {";
      for (int r = 0; r < kSumLanes; ++r) o_ << " " << p(r) << " += " << term(r == 0 ? std::string("j") : "(j + " + std::to_string(r) + ")") << ";";
      o_ << " }\n";
      j = end;
    }
    for (; j <= hi; ++j) o_ << "  " << p((j - lo) % kSumLanes) << " += " << term(std::to_string(j)) << ";\n";
    return combine(0, m);
  }
  // s = init + lanes (init empty: the lanes alone; no terms: init, or 0)
  template <class Term>
  void sum(const char* s, const std::string& init, int lo, int hi, Term&& term) {
    const std::string l = lanes(lo, hi, term);
    if (l.empty()) o_ << "  " << s << " = " << (init.empty() ? std::string("0.0") : init) << ";\n";
    else if (init.empty()) o_ << "  " << s << " = " << l << ";\n";
    else o_ << "  " << s << " = " << init << " + " << l << ";\n";
  }
  long terms() const { return terms_; }
  // s = 2·Σ_{j=lo..hi} term(j) (+ mid·mid for even k): the symmetric Cauchy product of square
  // and sqrt, as the interpreter forms it
  template <class Term>
  void symmetric(int lo, int hi, int k, Term&& term, const std::string& mid) {
    sum("s", "", lo, hi, term);
    o_ << "  s = 2.0 * s;\n";
    if (k % 2 == 0) o_ << "  s += " << mid << " * " << mid << ";\n";
  }
  std::ostringstream& out() { return o_; }

 private:
  // lanes [a, a + m) combined pairwise: ((p0 + p1) + (p2 + p3)) …
  static std::string combine(int a, int m) {
    if (m == 1) return "p" + std::to_string(a);
    const int h = (m + 1) / 2;
    return "(" + combine(a, h) + " + " + combine(a + h, m - h) + ")";
  }
  std::size_t S_;
  std::ostringstream& o_;
  int max_unrolled_;
  long terms_ = 0;
};

// The interpreter's unary(op, c, k, v) as an expression in v
std::string unary_expr(Op op, const std::string& c, int k, const std::string& v) {
  switch (op) {
    case Op::neg: return "-(" + v + ")";
    case Op::scale: return "(" + v + ") * " + c;
    case Op::divc: return "(" + v + ") / " + c;
    case Op::shift: return k == 0 ? "(" + v + ") + " + c : v;
    case Op::rsub: return k == 0 ? c + " - (" + v + ")" : "-(" + v + ")";
    default: return v;
  }
}

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (const unsigned char ch : s) {
    h ^= ch;
    h *= 1099511628211ull;
  }
  return h;
}

}  // namespace

// Kernel size: every sum unrolled while the kernel has at most kMaxUnrolledKernelTerms terms in
// all, else sums of more than 8 terms as loops: small kernels gain from full unrolling, large
// ones (the ascent's at order 20, ≈ 10 000 terms) only lose instruction-cache and compile time
// (measurements: docs/performance.md §8).
constexpr long kMaxUnrolledKernelTerms = 3000;

std::string TaylorTape::kernel_source() const {
  long terms = 0;
  std::string src = kernel_source(1 << 20, &terms);
  if (terms > kMaxUnrolledKernelTerms) src = kernel_source(8, &terms);
  return src;
}

std::string TaylorTape::kernel_source(int max_unrolled, long* terms) const {
  const int K = order_;
  const auto& nodes = tape_.nodes();
  std::ostringstream o;
  KernelWriter w(stride_, o, max_unrolled);
  auto d = [&](std::int32_t j) { return j >= 0 ? deg_[static_cast<std::size_t>(j)] : 0; };
  o << "// trajopt compiled Taylor kernel: " << fused_.size() << " instructions, order " << K << ", " << num_states_
    << " states (lib/integrators/taylor/compiled_kernel.hpp)\n"
       // the compiler's built-ins (the functions std:: names call) instead of <cmath>, whose
       // parsing is a tenth of a small kernel's compile time
       "namespace m {\n"
       "inline double sqrt(double x) { return __builtin_sqrt(x); }\n"
       "inline double fabs(double x) { return __builtin_fabs(x); }\n"
       "inline bool isfinite(double x) { return __builtin_isfinite(x); }\n"
       "inline double pow(double x, double y) { return __builtin_pow(x, y); }\n"
       "inline double exp(double x) { return __builtin_exp(x); }\n"
       "inline double log(double x) { return __builtin_log(x); }\n"
       "inline double sin(double x) { return __builtin_sin(x); }\n"
       "inline double cos(double x) { return __builtin_cos(x); }\n"
       "inline double tan(double x) { return __builtin_tan(x); }\n"
       "inline double asin(double x) { return __builtin_asin(x); }\n"
       "inline double acos(double x) { return __builtin_acos(x); }\n"
       "inline double atan(double x) { return __builtin_atan(x); }\n"
       "inline double atan2(double y, double x) { return __builtin_atan2(y, x); }\n"
       "}  // namespace m\n"
       "extern \"C\" int trajopt_taylor_kernel(double* __restrict c, const double* __restrict q) {\n"
       "  double s, num, p0, p1, p2, p3;\n"
       "  (void)s; (void)num; (void)q; (void)p0; (void)p1; (void)p2; (void)p3;\n";
  for (int k = 0; k < K; ++k) {
    const std::string dk = KernelWriter::num(static_cast<double>(k));
    for (std::size_t i = 0; i < fused_.size(); ++i) {
      const Fused& f = fused_[i];
      const Node& n = nodes[static_cast<std::size_t>(f.id)];
      if (k > d(f.id)) continue;
      const int da = d(n.a), db = d(n.b), dw = d(n.aux);
      const std::string cq = "q[" + std::to_string(4 * i) + "]";
      auto y = [&](int j) { return w.c(f.store, j); };
      auto a = [&](int j) { return w.c(n.a, j); };
      auto b = [&](int j) { return w.c(n.b, j); };
      auto x = [&](int j) { return w.c(n.aux, j); };
      // the same at an index expression, and k − j, j as doubles
      auto A = [&](const std::string& j) { return w.c(n.a, j); };
      auto B = [&](const std::string& j) { return w.c(n.b, j); };
      auto X = [&](const std::string& j) { return w.c(n.aux, j); };
      auto Y = [&](const std::string& j) { return w.c(f.store, j); };
      auto km = [&](const std::string& j) { return "(" + std::to_string(k) + " - " + j + ")"; };
      auto dbl = [](const std::string& e) { return "static_cast<double>(" + e + ")"; };
      // the value v through the fused unary operations, stored at order k
      auto store = [&](const std::string& v) {
        std::string e = v;
        for (int p = 0; p < f.npost; ++p) e = unary_expr(f.post_op[p], "q[" + std::to_string(4 * i + 1 + static_cast<std::size_t>(p)) + "]", k, e);
        o << "  " << y(k) << " = " << e << ";\n";
      };
      switch (n.op) {
        case Op::constant:
        case Op::input: break;
        case Op::add: store(a(k) + " + " + b(k)); break;
        case Op::sub: store(a(k) + " - " + b(k)); break;
        case Op::neg:
        case Op::scale:
        case Op::divc:
        case Op::shift:
        case Op::rsub: store(unary_expr(n.op, cq, k, a(k))); break;
        case Op::mul:
          w.sum("s", "", std::max(0, k - db), std::min(k, da), [&](const std::string& j) { return A(j) + " * " + B(km(j)); });
          store("s");
          break;
        case Op::square:
          w.symmetric(std::max(0, k - da), (k + 1) / 2 - 1, k, [&](const std::string& j) { return A(j) + " * " + A(km(j)); }, a(k / 2));
          store("s");
          break;
        case Op::div:
          if (k == 0) {
            o << "  if (" << b(0) << " == 0.0) return 1;\n  " << y(0) << " = " << a(0) << " / " << b(0) << ";\n";
            o << "  const double r" << i << " = 1.0 / " << b(0) << ";\n";  // the reciprocal (taylor_tape.hpp, "Divisions")
          } else {
            w.sum("s", a(k), 1, std::min(k, db), [&](const std::string& j) { return "-(" + B(j) + " * " + Y(km(j)) + ")"; });
            o << "  " << y(k) << " = s * r" << i << ";\n";
          }
          break;
        case Op::rdiv:
          if (k == 0) {
            o << "  if (" << a(0) << " == 0.0) return 1;\n  " << y(0) << " = " << cq << " / " << a(0) << ";\n";
            o << "  const double r" << i << " = -1.0 / " << a(0) << ";\n";
          } else {
            w.sum("s", "", 1, std::min(k, da), [&](const std::string& j) { return A(j) + " * " + Y(km(j)); });
            o << "  " << y(k) << " = s * r" << i << ";\n";
          }
          break;
        case Op::sqrt:
          if (k == 0) {
            o << "  if (!(" << a(0) << " > 0.0)) return 1;\n  " << y(0) << " = m::sqrt(" << a(0) << ");\n";
            o << "  const double r" << i << " = 0.5 / " << y(0) << ";\n";
          } else {
            w.symmetric(1, (k + 1) / 2 - 1, k, [&](const std::string& j) { return Y(j) + " * " + Y(km(j)); }, y(k / 2));
            o << "  " << y(k) << " = (" << a(k) << " - s) * r" << i << ";\n";
          }
          break;
        case Op::pow:
          if (k == 0) {
            o << "  if (" << a(0) << " == 0.0) return 1;\n  " << y(0) << " = m::pow(" << a(0) << ", " << cq << ");\n";
          } else {
            w.sum("s", "", std::max(0, k - da), k - 1, [&](const std::string& j) {
              return "(" + cq + " * " + dbl(km(j)) + " - " + dbl(j) + ") * " + A(km(j)) + " * " + Y(j);
            });
            o << "  " << y(k) << " = s / (" << dk << " * " << a(0) << ");\n";
          }
          break;
        case Op::exp:
          if (k == 0) {
            o << "  " << y(0) << " = m::exp(" << a(0) << ");\n";
          } else {
            w.sum("s", "", 1, std::min(k, da), [&](const std::string& j) { return dbl(j) + " * " + A(j) + " * " + Y(km(j)); });
            o << "  " << y(k) << " = s / " << dk << ";\n";
          }
          break;
        case Op::log:
          if (k == 0) {
            o << "  if (!(" << a(0) << " > 0.0)) return 1;\n  " << y(0) << " = m::log(" << a(0) << ");\n";
          } else {
            w.sum("s", "", std::max(1, k - da), k - 1, [&](const std::string& j) { return dbl(j) + " * " + Y(j) + " * " + A(km(j)); });
            o << "  " << y(k) << " = (" << a(k) << " - s / " << dk << ") / " << a(0) << ";\n";
          }
          break;
        case Op::sin:
        case Op::cos:
        case Op::tan:
          if (k == 0) {
            o << "  " << y(0) << " = m::" << (n.op == Op::sin ? "sin" : n.op == Op::cos ? "cos" : "tan") << "(" << a(0) << ");\n";
          } else {
            w.sum("s", "", 1, std::min(k, da), [&](const std::string& j) { return dbl(j) + " * " + A(j) + " * " + X(km(j)); });
            if (n.op == Op::sin) o << "  " << y(k) << " = s / " << dk << ";\n";
            else if (n.op == Op::cos) o << "  " << y(k) << " = -s / " << dk << ";\n";
            else o << "  " << y(k) << " = " << a(k) << " + s / " << dk << ";\n";
          }
          break;
        case Op::atan:
        case Op::asin:
        case Op::acos:
        case Op::atan2:
          if (k == 0) {
            if (n.op == Op::atan2) {
              o << "  if (" << a(0) << " == 0.0 && " << b(0) << " == 0.0) return 1;\n  " << y(0) << " = m::atan2(" << a(0) << ", " << b(0) << ");\n";
            } else if (n.op == Op::atan) {
              o << "  " << y(0) << " = m::atan(" << a(0) << ");\n";
            } else {
              o << "  if (!(m::fabs(" << a(0) << ") < 1.0)) return 1;\n  " << y(0) << " = m::" << (n.op == Op::asin ? "asin" : "acos") << "(" << a(0) << ");\n";
            }
          } else {
            if (n.op == Op::atan2) {
              w.sum("num", "", 0, k - 1, [&](const std::string& j) {
                return dbl(km(j)) + " * (" + B(j) + " * " + A(km(j)) + " - " + A(j) + " * " + B(km(j)) + ")";
              });
            } else {
              o << "  num = " << (n.op == Op::acos ? "-" + dk : dk) << " * " << a(k) << ";\n";
            }
            w.sum("num", "num", 1, std::min(k - 1, dw), [&](const std::string& j) { return "-(" + X(j) + " * " + dbl(km(j)) + " * " + Y(km(j)) + ")"; });
            o << "  " << y(k) << " = num / (" << dk << " * " << x(0) << ");\n";
          }
          break;
      }
      if (k == 0 && n.op != Op::constant && n.op != Op::input) o << "  if (!m::isfinite(" << y(0) << ")) return 1;\n";
    }
    // close the states: x_i[k+1] = (dx_i/dt)[k] / (k+1)
    const auto& in = tape_.inputs();
    const auto& out = tape_.outputs();
    for (int s = 0; s < num_states_; ++s)
      o << "  " << w.c(in[static_cast<std::size_t>(1 + s)], k + 1) << " = " << w.c(out[static_cast<std::size_t>(s)], k) << " * (1.0 / "
        << KernelWriter::num(static_cast<double>(k + 1)) << ");\n";
  }
  o << "  return 0;\n}\n";
  if (terms != nullptr) *terms = w.terms();
  return o.str();
}

// The instruction constants of the kernel's q argument (kernel_source): four per instruction.
void TaylorTape::write_kernel_constants() {
  const auto& nodes = tape_.nodes();
  kernel_q_.assign(4 * fused_.size(), 0.0);
  for (std::size_t i = 0; i < fused_.size(); ++i) {
    kernel_q_[4 * i] = nodes[static_cast<std::size_t>(fused_[i].id)].c;
    for (int p = 0; p < fused_[i].npost; ++p) kernel_q_[4 * i + 1 + static_cast<std::size_t>(p)] = fused_[i].post_c[p];
  }
}

namespace {
// Deferred compilation (defer_kernel_compilation): structures being compiled in the background,
// failures not yet reported, the compiler processes running, and the workers to join.
struct Deferred {
  std::mutex mutex;
  std::condition_variable cv;
  bool on = false;
  int running = 0;
  std::set<std::vector<std::int64_t>> pending;
  std::map<std::vector<std::int64_t>, std::string> failed;
  std::vector<std::thread> workers;
};
Deferred deferred;
std::mutex by_structure_mutex;
std::map<std::vector<std::int64_t>, KernelFn> by_structure;

int max_parallel_compilers() { return static_cast<int>(std::max(1u, std::thread::hardware_concurrency())); }
}  // namespace

KernelFn kernel_for(const std::vector<std::int64_t>& key, const std::function<std::string()>& source, std::string& error,
                    bool* pending) {
  if (pending != nullptr) *pending = false;
  {
    std::lock_guard<std::mutex> dl(deferred.mutex);
    if (const auto f = deferred.failed.find(key); f != deferred.failed.end()) {
      error = f->second;
      deferred.failed.erase(f);
      return nullptr;
    }
    if (deferred.pending.count(key) != 0) {
      if (pending != nullptr) *pending = true;
      return nullptr;
    }
  }
  std::unique_lock<std::mutex> lock(by_structure_mutex);
  if (const auto it = by_structure.find(key); it != by_structure.end()) return it->second;
  std::unique_lock<std::mutex> dl(deferred.mutex);
  if (deferred.on && pending != nullptr) {
    // compile in the background, at most max_parallel_compilers() compilers at a time
    deferred.pending.insert(key);
    *pending = true;
    deferred.workers.emplace_back([key, src = source()] {
      {
        std::unique_lock<std::mutex> l(deferred.mutex);
        deferred.cv.wait(l, [] { return deferred.running < max_parallel_compilers(); });
        ++deferred.running;
      }
      std::string err;
      const KernelFn fn = load_kernel(src, err);
      {
        std::lock_guard<std::mutex> bl(by_structure_mutex);
        if (fn != nullptr) by_structure.emplace(key, fn);
      }
      std::lock_guard<std::mutex> l(deferred.mutex);
      --deferred.running;
      deferred.pending.erase(key);
      if (fn == nullptr) deferred.failed.emplace(key, err);
      deferred.cv.notify_all();
    });
    return nullptr;
  }
  dl.unlock();
  KernelFn fn = load_kernel(source(), error);
  if (fn != nullptr) by_structure.emplace(key, fn);
  return fn;
}

void defer_kernel_compilation(bool on) {
  std::vector<std::thread> workers;
  {
    std::lock_guard<std::mutex> l(deferred.mutex);
    deferred.on = on;
    if (on) return;
    workers.swap(deferred.workers);
  }
  for (std::thread& w : workers) w.join();
}

// Everything kernel_source() depends on, as integers (kernel_for's key).
std::vector<std::int64_t> TaylorTape::kernel_key() const {
  std::vector<std::int64_t> k{order_, static_cast<std::int64_t>(stride_), num_states_, static_cast<std::int64_t>(tape_.size())};
  for (const std::int32_t i : tape_.inputs()) k.push_back(i);
  k.push_back(-1);
  for (const std::int32_t o : tape_.outputs()) k.push_back(o);
  k.push_back(-1);
  auto d = [&](std::int32_t j) { return j >= 0 ? deg_[static_cast<std::size_t>(j)] : 0; };
  for (const Fused& f : fused_) {
    const Node& n = tape_.nodes()[static_cast<std::size_t>(f.id)];
    k.insert(k.end(), {static_cast<std::int64_t>(n.op), f.id, f.store, n.a, n.b, n.aux, d(f.id), d(n.a), d(n.b), d(n.aux), f.npost});
    for (int p = 0; p < f.npost; ++p) k.push_back(static_cast<std::int64_t>(f.post_op[p]));
  }
  return k;
}

std::string kernel_cache_dir() {
  if (const char* d = std::getenv("TRAJOPT_KERNEL_CACHE"); d != nullptr && *d != '\0') return d;
  if (const char* d = std::getenv("XDG_CACHE_HOME"); d != nullptr && *d != '\0') return std::string(d) + "/trajopt/kernels";
  if (const char* d = std::getenv("HOME"); d != nullptr && *d != '\0') return std::string(d) + "/.cache/trajopt/kernels";
  return "/tmp/trajopt-kernels-" + std::to_string(::getuid());
}

namespace {
// Compile time is the wall time during which at least one compiler runs (compilers running in
// parallel count once).
std::mutex stats_mutex;
KernelCompileStats stats;
int compilers_running = 0;
std::chrono::steady_clock::time_point compiling_since;
void compiler_started() {
  std::lock_guard<std::mutex> l(stats_mutex);
  if (compilers_running++ == 0) compiling_since = std::chrono::steady_clock::now();
}
void compiler_ended() {
  std::lock_guard<std::mutex> l(stats_mutex);
  ++stats.compiled;
  if (--compilers_running == 0) stats.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - compiling_since).count();
}
}  // namespace

KernelCompileStats kernel_compile_stats() {
  std::lock_guard<std::mutex> lock(stats_mutex);
  return stats;
}

KernelFn load_kernel(const std::string& source, std::string& error) {
  namespace fs = std::filesystem;
  const char* cxx_env = std::getenv("TRAJOPT_CXX");
  const std::string cxx = cxx_env != nullptr && *cxx_env != '\0' ? cxx_env : "c++";
  const std::string flags = kKernelFlags;
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(fnv1a(cxx + " " + flags + "\n" + source)));
  const fs::path dir = kernel_cache_dir();
  if (dir.string().find('\'') != std::string::npos || cxx.find('\'') != std::string::npos) {
    error = "the kernel cache path and the compiler must not contain a single quote: " + dir.string();
    return nullptr;
  }
  const fs::path so = dir / ("k" + std::string(hex) + ".so");
  std::error_code ec;
  if (!fs::exists(so, ec)) {
    fs::create_directories(dir, ec);
    if (ec) {
      error = "cannot create the kernel cache " + dir.string() + ": " + ec.message();
      return nullptr;
    }
    static std::atomic<int> serial{0};  // threads of one process compile under distinct names
    const std::string tmp = (dir / ("k" + std::string(hex) + "." + std::to_string(::getpid()) + "_" + std::to_string(serial++))).string();
    std::ofstream(tmp + ".cpp") << source;
    const std::string cmd = cxx + " " + flags + " -o '" + tmp + ".so' '" + tmp + ".cpp' > '" + tmp + ".log' 2>&1";
    compiler_started();
    const int rc = std::system(cmd.c_str());
    compiler_ended();
    if (rc != 0) {
      std::ifstream log(tmp + ".log");
      std::string first;
      std::getline(log, first);
      error = "kernel compilation failed (" + cmd.substr(0, cmd.find(" -o ")) + ", status " + std::to_string(rc) + ")" +
              (first.empty() ? std::string() : ": " + first);
      fs::remove(tmp + ".cpp", ec);
      fs::remove(tmp + ".so", ec);
      fs::remove(tmp + ".log", ec);
      return nullptr;
    }
    fs::rename(tmp + ".so", so, ec);  // atomic: a concurrent process either sees it whole or not at all
    fs::remove(tmp + ".cpp", ec);
    fs::remove(tmp + ".log", ec);
    if (!fs::exists(so)) {
      error = "cannot store the kernel in " + so.string();
      return nullptr;
    }
  }
  void* h = ::dlopen(so.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (h == nullptr) {
    error = std::string("cannot load ") + so.string() + ": " + ::dlerror();
    return nullptr;
  }
  auto* fn = reinterpret_cast<KernelFn>(::dlsym(h, "trajopt_taylor_kernel"));
  if (fn == nullptr) {
    error = "no trajopt_taylor_kernel in " + so.string();
    return nullptr;
  }
  return fn;  // never unloaded (dlopen of the same file again returns the same handle)
}

}  // namespace trajopt::taylor
