#include "integrators/taylor/taylor_tape.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "integrators/taylor/compiled_kernel.hpp"

namespace trajopt::taylor {

std::string_view to_string(TaylorStatus s) {
  switch (s) {
    case TaylorStatus::ok: return "ok";
    case TaylorStatus::zero_divisor: return "zero_divisor";
    case TaylorStatus::zero_sqrt: return "zero_sqrt";
    case TaylorStatus::zero_pow_base: return "zero_pow_base";
    case TaylorStatus::domain: return "domain";
    case TaylorStatus::non_finite: return "non_finite";
  }
  return "?";
}

TaylorTape::TaylorTape(Tape tape, int num_states, int order) : tape_(std::move(tape)), num_states_(num_states) {
  if (num_states < 0 || static_cast<int>(tape_.inputs().size()) != 1 + num_states)
    throw std::invalid_argument("TaylorTape: the tape needs inputs t, x_0..x_{N-1}");
  if (static_cast<int>(tape_.outputs().size()) < num_states)
    throw std::invalid_argument("TaylorTape: the tape needs N derivative outputs");
  // Dead-code elimination: only nodes that reach an output are evaluated. One backward sweep
  // suffices: the only forward references (sin → its cos partner, tan → its square) point at
  // nodes whose own arguments are the referring node's argument or the node itself.
  const auto& nodes = tape_.nodes();
  std::vector<char> live(nodes.size(), 0);
  for (const std::int32_t o : tape_.outputs()) live[static_cast<std::size_t>(o)] = 1;
  for (std::size_t i = nodes.size(); i-- > 0;) {
    if (!live[i]) continue;
    for (const std::int32_t d : {nodes[i].a, nodes[i].b, nodes[i].aux})
      if (d >= 0) live[static_cast<std::size_t>(d)] = 1;
  }
  for (std::size_t i = 0; i < nodes.size(); ++i)
    if (live[i] && nodes[i].op != Op::input && nodes[i].op != Op::constant) program_.push_back(static_cast<std::int32_t>(i));
  compute_degrees();
  fuse();
  lag_.assign(nodes.size(), 0);
  std::size_t n_sqrt = 0;
  for (const std::int32_t id : program_) n_sqrt += nodes[static_cast<std::size_t>(id)].op == Op::sqrt ? 1 : 0;
  lagged_.reserve(n_sqrt);
  set_order(order);
}

TaylorTape::TaylorTape(const TaylorTape& o)
    : tape_(o.tape_), num_states_(o.num_states_), order_(o.order_), stride_(o.stride_), coef_(o.coef_), program_(o.program_),
      deg_(o.deg_), fused_(o.fused_), t0_(o.t0_), complete_(o.complete_), failed_node_(o.failed_node_), one_sided_sqrt_(o.one_sided_sqrt_), sweeps_(o.sweeps_),
      extra_passes_(o.extra_passes_), lag_(o.lag_), lagged_(o.lagged_), prev_states_(o.prev_states_) {
  compiled_ = o.compiled_;
  kernel_ = o.kernel_;
  kernel_order_ = o.kernel_order_;
  kernel_q_ = o.kernel_q_;
  kernel_error_ = o.kernel_error_;
  lag_set_ = o.lag_set_;
  lagged_.reserve(o.lagged_.capacity());
  link();
}

TaylorTape& TaylorTape::operator=(const TaylorTape& o) {
  if (this != &o) {
    TaylorTape tmp(o);
    *this = std::move(tmp);
  }
  return *this;
}

// The fused program with its coefficient pointers resolved into storage `base` (node-major,
// `stride` coefficients per node): instr_ over coef_, ext_instr_ over ext_coef_.
template <class T>
void TaylorTape::build_program(T* base, std::size_t stride, std::vector<InstrT<T>>& out) const {
  out.clear();
  out.reserve(fused_.size());  // keeps its capacity: no allocation on a re-link
  for (const Fused& f : fused_) {
    const Node& n = tape_.nodes()[static_cast<std::size_t>(f.id)];
    auto at = [&](std::int32_t j) -> T* { return j >= 0 ? base + static_cast<std::size_t>(j) * stride : nullptr; };
    auto d = [&](std::int32_t j) { return j >= 0 ? deg_[static_cast<std::size_t>(j)] : 0; };
    InstrT<T> in{n.op, f.id, at(f.store), at(n.a), at(n.b), at(n.aux), n.c, d(f.id), d(n.a), d(n.b), d(n.aux), f.npost, {}, {}};
    for (int i = 0; i < f.npost; ++i) {
      in.post_op[i] = f.post_op[i];
      in.post_c[i] = f.post_c[i];
    }
    out.push_back(in);
  }
}

// Constants: their value at order 0 of `base` (zero above, written once).
template <class T>
void TaylorTape::write_constants(T* base, std::size_t stride) const {
  for (std::size_t i = 0; i < tape_.size(); ++i)
    if (tape_.nodes()[i].op == Op::constant) base[i * stride] = tape_.nodes()[i].c;
}

// Resolves the coefficient pointers of the program (after coef_ was (re)allocated or copied).
void TaylorTape::link() {
  ext_order_ = -1;  // stale with the constants and storage; expand_extended re-links it
  build_program(coef_.data(), stride_, instr_);
}

namespace {
bool is_unary_constant_op(Op op) {
  return op == Op::scale || op == Op::shift || op == Op::rsub || op == Op::divc || op == Op::neg;
}
// Operations whose recurrence does not read the node's own lower coefficients: their value can
// be transformed before it is stored.
bool is_stateless(Op op) {
  return is_unary_constant_op(op) || op == Op::add || op == Op::sub || op == Op::mul || op == Op::square;
}
}  // namespace

// Fusion (header comment). A unary constant operation u whose argument p is a live stateless
// operation used by u alone (not an output, no other argument or aux reference) is appended to
// p's post-operations and p then stores into u's slot; u leaves the program. Degrees: a unary
// constant operation has its argument's degree, so p's bound is u's.
void TaylorTape::fuse() {
  const auto& nodes = tape_.nodes();
  std::vector<int> uses(nodes.size(), 0);
  for (const std::int32_t id : program_) {
    const Node& n = nodes[static_cast<std::size_t>(id)];
    for (const std::int32_t d : {n.a, n.b, n.aux})
      if (d >= 0) ++uses[static_cast<std::size_t>(d)];
  }
  for (const std::int32_t o : tape_.outputs()) uses[static_cast<std::size_t>(o)] += 2;  // never fused away
  // where[node] = index in fused_ of the instruction that currently produces node's value
  std::vector<std::int32_t> where(nodes.size(), -1);
  fused_.clear();
  fused_.reserve(program_.size());
  for (const std::int32_t id : program_) {
    const Node& n = nodes[static_cast<std::size_t>(id)];
    if (is_unary_constant_op(n.op) && n.a >= 0 && uses[static_cast<std::size_t>(n.a)] == 1) {
      const std::int32_t w = where[static_cast<std::size_t>(n.a)];
      if (w >= 0) {
        Fused& p = fused_[static_cast<std::size_t>(w)];
        if (is_stateless(nodes[static_cast<std::size_t>(p.id)].op) && p.npost < Instr::max_post) {
          p.post_op[p.npost] = n.op;
          p.post_c[p.npost] = n.c;
          p.post_id[p.npost] = id;
          ++p.npost;
          p.store = id;
          where[static_cast<std::size_t>(id)] = w;
          continue;
        }
      }
    }
    where[static_cast<std::size_t>(id)] = static_cast<std::int32_t>(fused_.size());
    fused_.push_back(Fused{id, id, 0, {}, {}, {}});
  }
}

// Degree bounds (header comment). The states' degrees are the least fixed point of
// deg x_i = deg(dx_i/dt) + 1, found by iterating from 0: the degrees only grow, a state whose
// degree is finite depends on the others through an acyclic chain of at most N links, so one
// still growing after N + 1 rounds is unbounded (e.g. x' = x).
void TaylorTape::compute_degrees() {
  constexpr int inf = unbounded();
  const auto& nodes = tape_.nodes();
  const auto& in = tape_.inputs();
  const auto& out = tape_.outputs();
  auto sat = [](long v) { return v >= inf ? inf : static_cast<int>(v); };
  deg_.assign(nodes.size(), 0);
  std::vector<int> state_deg(static_cast<std::size_t>(num_states_), 0);
  for (int round = 0;; ++round) {
    for (int i = 0; i < num_states_; ++i)
      deg_[static_cast<std::size_t>(in[static_cast<std::size_t>(1 + i)])] = state_deg[static_cast<std::size_t>(i)];
    deg_[static_cast<std::size_t>(in[0])] = 1;  // t
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      const Node& n = nodes[i];
      if (n.op == Op::input) continue;
      const int da = n.a >= 0 ? deg_[static_cast<std::size_t>(n.a)] : 0;
      const int db = n.b >= 0 ? deg_[static_cast<std::size_t>(n.b)] : 0;
      int d = inf;
      switch (n.op) {
        case Op::constant: d = 0; break;
        case Op::add:
        case Op::sub: d = std::max(da, db); break;
        case Op::neg:
        case Op::scale:
        case Op::divc:
        case Op::shift:
        case Op::rsub: d = da; break;
        case Op::mul: d = sat(static_cast<long>(da) + db); break;
        case Op::square: d = sat(2L * da); break;
        case Op::div: d = db == 0 ? da : inf; break;
        case Op::atan2: d = da == 0 && db == 0 ? 0 : inf; break;
        default: d = da == 0 ? 0 : inf; break;  // transcendental of a non-constant: a series
      }
      deg_[i] = d;
    }
    bool changed = false;
    for (int i = 0; i < num_states_; ++i) {
      const int f = deg_[static_cast<std::size_t>(out[static_cast<std::size_t>(i)])];
      int nd = f >= inf ? inf : f + 1;
      int& sd = state_deg[static_cast<std::size_t>(i)];
      if (nd != sd && round > num_states_ + 1) nd = inf;
      if (nd != sd) {
        sd = nd;
        changed = true;
      }
    }
    if (!changed) break;
  }
}

void TaylorTape::set_order(int order) {
  if (order < 1) throw std::invalid_argument("TaylorTape: order must be >= 1");
  order_ = order;
  stride_ = static_cast<std::size_t>(order) + 1;
  coef_.assign(tape_.size() * stride_, 0.0);
  prev_states_.assign(static_cast<std::size_t>(num_states_) * stride_, 0.0);
  link();
  write_constants(coef_.data(), stride_);
  complete_ = false;
}

void TaylorTape::update_constants(const std::vector<double>& c) {
  tape_.set_constants(c);
  for (Fused& f : fused_)
    for (int i = 0; i < f.npost; ++i) f.post_c[i] = c[static_cast<std::size_t>(f.post_id[i])];
  // the same program over the same storage: only its constants change
  for (std::size_t i = 0; i < fused_.size(); ++i) {
    instr_[i].c = tape_.nodes()[static_cast<std::size_t>(fused_[i].id)].c;
    for (int p = 0; p < fused_[i].npost; ++p) instr_[i].post_c[p] = fused_[i].post_c[p];
  }
  ext_order_ = -1;  // the extended program re-links with the new constants (expand_extended)
  if (!kernel_q_.empty()) write_kernel_constants();
  write_constants(coef_.data(), stride_);
  complete_ = false;
  failed_node_ = -1;
}

TaylorStatus TaylorTape::expand(double t0, const double* x0, bool all_nodes_to_order_K) {
  failed_node_ = -1;
  complete_ = false;
  t0_ = t0;
  sweeps_ = 1;
  extra_passes_ = 0;
  lagged_.clear();  // keeps its capacity
  const int K = order_;
  const auto& in = tape_.inputs();
  double* tc = coef_.data() + static_cast<std::size_t>(in[0]) * stride_;
  tc[0] = t0;
  tc[1] = 1.0;
  for (int k = 2; k <= K; ++k) tc[k] = 0.0;
  for (int i = 0; i < num_states_; ++i) coef_[static_cast<std::size_t>(in[static_cast<std::size_t>(1 + i)]) * stride_] = x0[i];

  if (!(compiled_ && run_kernel())) {
    for (int k = 0; k < K; ++k) {
      if (const TaylorStatus s = run_pass(k, instr_); s != TaylorStatus::ok) return s;
      close_states(k);
    }
  }
  if (!lagged_.empty())
    if (const TaylorStatus s = resolve_lagged(); s != TaylorStatus::ok) return s;
  for (int i = 0; i < num_states_; ++i) {
    const double* x = state_series(i);
    if (!std::isfinite(x[K]) || !std::isfinite(x[K - 1])) return fail(TaylorStatus::non_finite, in[static_cast<std::size_t>(1 + i)]);
  }
  if (all_nodes_to_order_K) return complete();
  return TaylorStatus::ok;
}

// The compiled kernel of this tape and order (loaded on first use); false where it declines
// (special cases at order 0: the interpreter then expands from scratch) or is not available.
bool TaylorTape::run_kernel() {
  if (kernel_order_ != order_) {
    kernel_ = nullptr;
    kernel_order_ = order_;
    if (kernel_error_.empty()) {
      bool pending = false;
      kernel_ = kernel_for(kernel_key(), [this] { return kernel_source(); }, kernel_error_, &pending);
      if (kernel_ != nullptr) {
        write_kernel_constants();
      } else if (pending) {
        kernel_order_ = -1;  // compiling in the background: the interpreter expands, ask again next time
      } else {
        static std::atomic<bool> warned{false};  // once per process
        if (!warned.exchange(true)) std::fprintf(stderr, "trajopt: warning: %s; TSI expands with the interpreter\n", kernel_error_.c_str());
      }
    }
  }
  if (kernel_ == nullptr || kernel_(coef_.data(), kernel_q_.data()) != 0) return false;
  if (lag_set_) {  // as the interpreter's pass at order 0 would reset them
    std::fill(lag_.begin(), lag_.end(), 0);
    lag_set_ = false;
  }
  return true;
}

void TaylorTape::close_states(int k) {
  const auto& in = tape_.inputs();
  const auto& out = tape_.outputs();
  const double inv = 1.0 / static_cast<double>(k + 1);
  for (int i = 0; i < num_states_; ++i) {
    const double f = coef_[static_cast<std::size_t>(out[static_cast<std::size_t>(i)]) * stride_ + static_cast<std::size_t>(k)];
    coef_[static_cast<std::size_t>(in[static_cast<std::size_t>(1 + i)]) * stride_ + static_cast<std::size_t>(k) + 1] = f * inv;
  }
}

// Coefficient k ≥ 1 of a one-sided √ of a (header comment); lag_[id] = m, or −1 while unknown.
double TaylorTape::lagged_sqrt(std::int32_t id, const double* a, const double* y, int k) const {
  const int m = lag_[static_cast<std::size_t>(id)];
  if (m < 0 || k < m || k + m > order_) return 0.0;
  if (k == m) return std::sqrt(a[2 * m]);
  double s = a[k + m];
  for (int j = m + 1; j < k; ++j) s -= y[j] * y[k + m - j];
  return s / (2.0 * y[m]);
}

// Fixed-point sweeps for one-sided square roots (header comment).
TaylorStatus TaylorTape::resolve_lagged() {
  const int K = order_;
  const auto& nodes = tape_.nodes();
  int k_start = 1;
  for (int sweep = 2; sweep <= K + 2; ++sweep) {
    int max_m = 0;
    for (const std::int32_t id : lagged_) {
      const double* a = node_series(nodes[static_cast<std::size_t>(id)].a);
      int j = 1;
      while (j <= K && a[j] == 0.0) ++j;
      int m = K + 1;  // no non-zero coefficient up to K: √ is 0 to every computed order
      if (j <= K) {
        if (j % 2 != 0) return fail(TaylorStatus::zero_sqrt, id);  // √τ^odd: no power series
        if (a[j] < 0.0) return fail(TaylorStatus::domain, id);
        m = j / 2;
      }
      if (lag_[static_cast<std::size_t>(id)] != m) k_start = 1;
      lag_[static_cast<std::size_t>(id)] = m;
      max_m = std::max(max_m, m);
    }
    for (int i = 0; i < num_states_; ++i)
      std::copy_n(state_series(i), stride_, prev_states_.data() + static_cast<std::size_t>(i) * stride_);
    for (int k = k_start; k < K; ++k) {
      if (const TaylorStatus s = run_pass(k, instr_); s != TaylorStatus::ok) return s;
      close_states(k);
      ++extra_passes_;
    }
    ++sweeps_;
    // lowest state order that changed in this sweep
    int d = K + 1;
    for (int i = 0; i < num_states_; ++i) {
      const double* x = state_series(i);
      const double* p = prev_states_.data() + static_cast<std::size_t>(i) * stride_;
      for (int k = 1; k < d; ++k)
        if (!(x[k] == p[k])) {
          d = k;
          break;
        }
    }
    if (d > K) return TaylorStatus::ok;
    // a lagged √ at pass k reads its argument at order k + m, which depends on states ≤ k + m
    k_start = std::max(1, d - max_m);
  }
  return fail(TaylorStatus::zero_sqrt, lagged_.front());  // did not settle
}

TaylorStatus TaylorTape::complete() {
  if (complete_) return TaylorStatus::ok;
  const TaylorStatus s = run_pass(order_, instr_);
  if (s == TaylorStatus::ok) complete_ = true;
  return s;
}

namespace {
// Σ_{j=lo..hi} term(j) in kSumLanes interleaved lanes (taylor_tape.hpp): lane r sums the terms
// j = lo + r, lo + r + kSumLanes, … in increasing j, starting from its first term; the lanes are
// then added pairwise, ((p0 + p1) + (p2 + p3)). Four short dependency chains instead of one long
// one (a convolution is a sum of up to K + 1 products). The compiled kernels
// (compiled_kernel.cpp) form the very same sums. An empty sum is 0.
// With a compile-time order (KC ≥ 0, run_pass_at) and bounds equal to the full ones FLO..FHI
// (no degree bound cuts the sum), the sum is unrolled at compile time: no loop and no loop-exit
// branch, whose misprediction — once per recurrence per order, since the trip count changes
// with k — costs about as much as the arithmetic at low orders. Same terms, same order.
template <class T>
inline T combine_lanes(const T* p, int m) {
  switch (m) {
    case 1: return p[0];
    case 2: return p[0] + p[1];
    case 3: return (p[0] + p[1]) + p[2];
    default: return (p[0] + p[1]) + (p[2] + p[3]);
  }
}
static_assert(kSumLanes == 4, "combine_lanes() adds four lanes");
template <int KC = -1, int FLO = 0, int FHI = 0, class T = double, class Term>
inline T lane_sum(int lo, int hi, Term&& term) {
  const int n = hi - lo + 1;
  if (n <= 0) return T(0);
  T p[kSumLanes]{};  // every lane used is set from its first term (the braces quiet -Wmaybe-uninitialized)
  if constexpr (KC >= 0 && FHI >= FLO) {
    if (lo == FLO && hi == FHI) {
      constexpr int NT = FHI - FLO + 1;
      [&]<int... J>(std::integer_sequence<int, J...>) {
        auto step = [&]<int I>() {
          if constexpr (I < kSumLanes) p[I] = term(FLO + I);
          else p[I % kSumLanes] += term(FLO + I);
        };
        (step.template operator()<J>(), ...);
      }(std::make_integer_sequence<int, NT>{});
      return combine_lanes(p, std::min(NT, kSumLanes));
    }
  }
  // run-time bounds: few branches (each trip count changes from one sum to the next)
  if (n < kSumLanes) {
    if (n == 1) return term(lo);
    if (n == 2) return term(lo) + term(lo + 1);
    return (term(lo) + term(lo + 1)) + term(lo + 2);
  }
  for (int r = 0; r < kSumLanes; ++r) p[r] = term(lo + r);
  int j = lo + kSumLanes;
  for (; j + kSumLanes - 1 <= hi; j += kSumLanes)
    for (int r = 0; r < kSumLanes; ++r) p[r] += term(j + r);
  switch (hi - j) {  // the last 0..3 terms, to lanes 0, 1, 2
    case 2: p[2] += term(j + 2); [[fallthrough]];
    case 1: p[1] += term(j + 1); [[fallthrough]];
    case 0: p[0] += term(j); break;
    default: break;
  }
  return combine_lanes(p, kSumLanes);
}
// s + Σ_{j=lo..hi} term(j), the sum formed by lane_sum (s alone if the sum is empty).
template <int KC = -1, int FLO = 0, int FHI = 0, class T, class Term>
inline T accumulate(T s, int lo, int hi, Term&& term) {
  if (hi < lo) return s;
  return s + lane_sum<KC, FLO, FHI, T>(lo, hi, term);
}
// Σ_{j=lo..hi} a[j]·b[k−j] (full bounds FLO..FHI for a compile-time order KC, as above)
template <int KC = -1, int FLO = 0, int FHI = 0, class T>
inline T conv(const T* a, const T* b, int k, int lo, int hi) {
  return lane_sum<KC, FLO, FHI, T>(lo, hi, [&](int j) { return a[j] * b[k - j]; });
}
// Σ_{j=lo..hi} j·a[j]·b[k−j], the same way.
template <int KC = -1, int FLO = 0, int FHI = 0, class T>
inline T wconv(const T* a, const T* b, int k, int lo, int hi) {
  return lane_sum<KC, FLO, FHI, T>(lo, hi, [&](int j) { return static_cast<T>(j) * a[j] * b[k - j]; });
}
// Coefficient k of a unary operation with the constant c applied to a value whose coefficient k
// is v (the shifts act on order 0 only).
template <class T>
inline T unary(Op op, double c, int k, T v) {
  switch (op) {
    case Op::neg: return -v;
    case Op::scale: return v * c;
    case Op::divc: return v / c;
    case Op::shift: return k == 0 ? v + c : v;
    case Op::rsub: return k == 0 ? c - v : -v;
    default: return v;
  }
}
}  // namespace

// The fused unary operations of n applied to its value (fuse()).
template <class T>
inline T TaylorTape::post(const InstrT<T>& n, int k, T v) {
  for (int i = 0; i < n.npost; ++i) v = unary(n.post_op[i], n.post_c[i], k, v);
  return v;
}

// One order of every recurrence. Every node refers to earlier nodes only, except the partner of
// sin/cos and the square of tan, of which only orders < k are read. Terms that are zero by the
// degree bounds are skipped (header comment): j ≤ d(a) for a[j], k − j ≤ d(b) for b[k − j].
// The recurrences of pow, exp, log and the trigonometric functions at order k: out of line and
// with run-time loops, so the unrolled passes stay small (they are rare in the models' tapes,
// and unrolled they cost instruction-cache misses in the long passes).
template <class T>
[[gnu::noinline]] TaylorStatus TaylorTape::transcendental(const InstrT<T>& n, int k) {
  const T dk = static_cast<T>(k);
  const std::int32_t id = n.id;
  T* const y = n.y;
  const T* const a = n.a;
  const T* const b = n.b;
  const T* const w = n.w;
  switch (n.op) {
    case Op::pow: {
      // p = a^α: p[k] = Σ_{j=0..k−1} (α(k−j) − j) a[k−j] p[j] / (k a[0])  (eq. 6.85)
      if (k == 0) {
        if (a[0] == 0.0) return fail(TaylorStatus::zero_pow_base, id);
        y[0] = std::pow(a[0], n.c);
      } else {
        const T s = lane_sum<-1, 0, 0, T>(std::max(0, k - n.da), k - 1, [&](int j) {
          return (static_cast<T>(n.c) * static_cast<T>(k - j) - static_cast<T>(j)) * a[k - j] * y[j];
        });
        y[k] = s / (dk * a[0]);
      }
      break;
    }
    case Op::exp: {
      // e[k] = (1/k) Σ_{j=1..k} j a[j] e[k−j]  (eq. 6.86)
      if (k == 0) {
        y[0] = std::exp(a[0]);
      } else {
        y[k] = wconv(a, y, k, 1, std::min(k, n.da)) / dk;
      }
      break;
    }
    case Op::log: {
      // l[k] = (a[k] − (1/k) Σ_{j=1..k−1} j l[j] a[k−j]) / a[0]
      if (k == 0) {
        if (a[0] < 0.0) return fail(TaylorStatus::domain, id);
        if (a[0] == 0.0) return fail(TaylorStatus::zero_divisor, id);
        y[0] = std::log(a[0]);
      } else {
        const T s = lane_sum<-1, 0, 0, T>(std::max(1, k - n.da), k - 1,
                                              [&](int j) { return static_cast<T>(j) * y[j] * a[k - j]; });
        y[k] = (a[k] - s / dk) / a[0];
      }
      break;
    }
    case Op::sin:
    case Op::cos: {
      // s[k] = (1/k) Σ j a[j] c[k−j];  c[k] = −(1/k) Σ j a[j] s[k−j]  (eqs. 6.87–6.88); each
      // reads its partner at orders < k only, so the pair can be evaluated in either order.
      if (k == 0) {
        y[0] = n.op == Op::sin ? std::sin(a[0]) : std::cos(a[0]);
      } else {
        const T s = wconv(a, w, k, 1, std::min(k, n.da));
        y[k] = n.op == Op::sin ? s / dk : -s / dk;
      }
      break;
    }
    case Op::tan: {
      // t' = a'(1 + t²), q = t²: t[k] = a[k] + (1/k) Σ_{j=1..k} j a[j] q[k−j]
      if (k == 0) {
        y[0] = std::tan(a[0]);
      } else {
        y[k] = a[k] + wconv(a, w, k, 1, std::min(k, n.da)) / dk;
      }
      break;
    }
    case Op::atan:
    case Op::asin:
    case Op::acos:
    case Op::atan2: {
      // y' · d = N, with d = aux and N = a' (atan, asin), −a' (acos), x y' − y x' (atan2).
      // Coefficient k−1 of y'·d: Σ_{j=0..k−1} d[j] (k−j) y[k−j] = N[k−1], hence
      // y[k] = (N[k−1] − Σ_{j=1..k−1} d[j] (k−j) y[k−j]) / (k d[0]).
      if (k == 0) {
        if (n.op == Op::atan2) {
          if (a[0] == 0.0 && b[0] == 0.0) return fail(TaylorStatus::zero_divisor, id);
          y[0] = std::atan2(a[0], b[0]);
        } else if (n.op == Op::atan) {
          y[0] = std::atan(a[0]);
        } else {
          if (std::fabs(a[0]) > 1.0) return fail(TaylorStatus::domain, id);
          if (std::fabs(a[0]) == 1.0) return fail(TaylorStatus::zero_sqrt, id);  // √(1 − a²) = 0 divides
          y[0] = n.op == Op::asin ? std::asin(a[0]) : std::acos(a[0]);
        }
      } else {
        T num = 0;
        if (n.op == Op::atan2) {
          num = lane_sum<-1, 0, 0, T>(0, k - 1,
                                         [&](int j) { return static_cast<T>(k - j) * (b[j] * a[k - j] - a[j] * b[k - j]); });
        } else {
          num = n.op == Op::acos ? -dk * a[k] : dk * a[k];
        }
        num = accumulate(num, 1, std::min(k - 1, n.dw), [&](int j) { return -(w[j] * static_cast<T>(k - j) * y[k - j]); });
        y[k] = num / (dk * w[0]);
      }
      break;
    }
    default: break;
  }
  return TaylorStatus::ok;
}

// KC ≥ 0: the pass of order KC, with the sums unrolled at compile time (accumulate()); KC = −1:
// any order k_arg.
// flatten: the sums, their terms and post() inlined whatever the size of the function (GCC's
// inliner gives up on the unrolled passes otherwise, and the calls cost more than the sums).
template <class T, int KC>
[[gnu::flatten]] TaylorStatus TaylorTape::run_pass_at(int k_arg, const std::vector<InstrT<T>>& program) {
  constexpr bool extended = !std::is_same_v<T, double>;
  const int k = KC >= 0 ? KC : k_arg;
  for (const InstrT<T>& n : program) {
    if (k > n.dy) continue;  // an exact zero, never written (set_order zeroed the storage)
    const std::int32_t id = n.id;
    T* const y = n.y;
    const T* const a = n.a;
    const T* const b = n.b;
    switch (n.op) {
      case Op::constant:
      case Op::input: break;
      case Op::add: y[k] = post(n, k, a[k] + b[k]); break;
      case Op::sub: y[k] = post(n, k, a[k] - b[k]); break;
      case Op::neg:
      case Op::scale:
      case Op::divc:
      case Op::shift:
      case Op::rsub: y[k] = post(n, k, unary(n.op, n.c, k, a[k])); break;
      case Op::mul: {
        // Cauchy product (Petrovic-T eq. 6.83).
        y[k] = post(n, k, conv<KC, 0, KC>(a, b, k, std::max(0, k - n.db), std::min(k, n.da)));
        break;
      }
      case Op::square: {
        // Symmetric Cauchy product: half the multiplications.
        T s = 2.0 * conv<KC, 0, (KC + 1) / 2 - 1>(a, a, k, std::max(0, k - n.da), (k + 1) / 2 - 1);
        if (k % 2 == 0) s += a[k / 2] * a[k / 2];
        y[k] = post(n, k, s);
        break;
      }
      case Op::div: {
        // q = a/b: q[k] = (a[k] − Σ_{j=1..k} b[j] q[k−j]) / b[0]  (eq. 6.84)
        if (k == 0) {
          if (b[0] == 0.0) return fail(TaylorStatus::zero_divisor, id);
          y[0] = a[0] / b[0];
        } else {
          // s − p is exactly s + (−p): the same rounding as subtracting term by term
          const T s = accumulate<KC, 1, KC>(a[k], 1, std::min(k, n.db), [&](int j) { return -(b[j] * y[k - j]); });
          y[k] = s * (T(1) / b[0]);  // by the reciprocal (taylor_tape.hpp, "Divisions")
        }
        break;
      }
      case Op::rdiv: {
        // q = c/b: as the quotient with a constant numerator series.
        if (k == 0) {
          if (a[0] == 0.0) return fail(TaylorStatus::zero_divisor, id);
          y[0] = n.c / a[0];
        } else {
          y[k] = conv<KC, 1, KC>(a, y, k, 1, std::min(k, n.da)) * (T(-1) / a[0]);
        }
        break;
      }
      case Op::sqrt: {
        // s = √a: s[k] = (a[k] − Σ_{j=1..k−1} s[j] s[k−j]) / (2 s[0]); a[0] = 0: one-sided
        // series of an even-order zero (header comment)
        if constexpr (extended) {
          // the extended pass (expand_extended) has no one-sided series: it is not used there
          if (k == 0 && !(a[0] > 0)) return fail(TaylorStatus::zero_sqrt, id);
          if (k == 0) {
            y[0] = std::sqrt(a[0]);
            break;
          }
        } else if (k == 0) {
          lag_[static_cast<std::size_t>(id)] = 0;
          if (a[0] < 0.0) return fail(TaylorStatus::domain, id);
          if (a[0] == 0.0) {
            if (!one_sided_sqrt_) return fail(TaylorStatus::zero_sqrt, id);
            lag_[static_cast<std::size_t>(id)] = -1;
            lag_set_ = true;
            lagged_.push_back(id);
            y[0] = 0.0;
          } else {
            y[0] = std::sqrt(a[0]);
          }
          break;
        } else if (lag_[static_cast<std::size_t>(id)] != 0) {
          y[k] = lagged_sqrt(id, a, y, k);
          break;
        }
        {
          T s = 2.0 * conv<KC, 1, (KC + 1) / 2 - 1>(y, y, k, 1, (k + 1) / 2 - 1);
          if (k % 2 == 0) s += y[k / 2] * y[k / 2];
          y[k] = (a[k] - s) * (T(0.5) / y[0]);
        }
        break;
      }
      default:
        if (const TaylorStatus st = transcendental(n, k); st != TaylorStatus::ok) return st;
        break;
    }
    if (k == 0 && !std::isfinite(y[0])) return fail(TaylorStatus::non_finite, id);
  }
  return TaylorStatus::ok;
}

// Orders 0..kMaxUnrolledOrder of the double pass run with a compile-time order (run_pass_at<double, k>),
// higher ones and the long-double pass with the order as a run-time value: unrolled passes above
// order ~12 hold more code per expansion than the instruction caches do, so they are not
// instantiated (the cap's measured effect: docs/performance.md §8).
template <class T>
TaylorStatus TaylorTape::run_pass(int k, const std::vector<InstrT<T>>& program) {
  if constexpr (std::is_same_v<T, double>) {
    using Pass = TaylorStatus (TaylorTape::*)(int, const std::vector<Instr>&);
    static constexpr auto passes = []<std::size_t... K>(std::index_sequence<K...>) {
      return std::array<Pass, sizeof...(K)>{&TaylorTape::run_pass_at<double, static_cast<int>(K)>...};
    }(std::make_index_sequence<kMaxUnrolledOrder + 1>{});
    if (k >= 0 && k <= kMaxUnrolledOrder) return (this->*passes[static_cast<std::size_t>(k)])(k, program);
  }
  return run_pass_at<T, -1>(k, program);
}

// Storage and program of the extended low orders (orders 0..L of every node, long double).
void TaylorTape::link_extended(int L) {
  ext_order_ = L;
  const auto stride = static_cast<std::size_t>(L) + 1;
  ext_coef_.assign(tape_.size() * stride, 0.0L);
  write_constants(ext_coef_.data(), stride);
  build_program(ext_coef_.data(), stride, ext_instr_);
}

TaylorStatus TaylorTape::expand_extended(int L, long double t0, const long double* x0) {
  if (L < 0 || L > order_) throw std::invalid_argument("TaylorTape::expand_extended: 0 <= L <= order");
  if (!lagged_.empty()) return TaylorStatus::zero_sqrt;  // the double expansion needed a one-sided √
  if (L != ext_order_ || ext_instr_.size() != instr_.size()) link_extended(L);
  const auto stride = static_cast<std::size_t>(L) + 1;
  const auto& in = tape_.inputs();
  const auto& out = tape_.outputs();
  long double* tc = ext_coef_.data() + static_cast<std::size_t>(in[0]) * stride;
  tc[0] = t0;
  if (L >= 1) tc[1] = 1.0L;
  for (int k = 2; k <= L; ++k) tc[k] = 0.0L;
  for (int i = 0; i < num_states_; ++i) ext_coef_[static_cast<std::size_t>(in[static_cast<std::size_t>(1 + i)]) * stride] = x0[i];
  const std::int32_t failed = failed_node_;
  for (int k = 0; k < L; ++k) {
    if (const TaylorStatus s = run_pass(k, ext_instr_); s != TaylorStatus::ok) {
      failed_node_ = failed;  // the double expansion stands
      return s;
    }
    const long double inv = 1.0L / static_cast<long double>(k + 1);
    for (int i = 0; i < num_states_; ++i) {
      const long double f = ext_coef_[static_cast<std::size_t>(out[static_cast<std::size_t>(i)]) * stride + static_cast<std::size_t>(k)];
      ext_coef_[static_cast<std::size_t>(in[static_cast<std::size_t>(1 + i)]) * stride + static_cast<std::size_t>(k) + 1] = f * inv;
    }
  }
  return TaylorStatus::ok;
}

}  // namespace trajopt::taylor
