#include "integrators/taylor/tape.hpp"

#include <bit>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace trajopt::taylor {

const char* op_name(Op op) {
  switch (op) {
    case Op::constant: return "constant";
    case Op::input: return "input";
    case Op::add: return "add";
    case Op::sub: return "sub";
    case Op::mul: return "mul";
    case Op::div: return "div";
    case Op::neg: return "neg";
    case Op::scale: return "scale";
    case Op::shift: return "shift";
    case Op::rsub: return "rsub";
    case Op::divc: return "divc";
    case Op::rdiv: return "rdiv";
    case Op::square: return "square";
    case Op::sqrt: return "sqrt";
    case Op::pow: return "pow";
    case Op::exp: return "exp";
    case Op::log: return "log";
    case Op::sin: return "sin";
    case Op::cos: return "cos";
    case Op::tan: return "tan";
    case Op::atan: return "atan";
    case Op::atan2: return "atan2";
    case Op::asin: return "asin";
    case Op::acos: return "acos";
  }
  return "?";
}

namespace detail {
Tape& active() {
  if (active_tape == nullptr)
    throw std::logic_error("taylor::Var: operation on a non-constant Var outside a taylor::Recording");
  return *active_tape;
}
}  // namespace detail

std::size_t Tape::KeyHash::operator()(const Key& k) const noexcept {
  std::uint64_t h = static_cast<std::uint64_t>(k.op);
  auto mix = [&h](std::uint64_t v) { h ^= v + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2); };
  mix(static_cast<std::uint32_t>(k.a));
  mix(static_cast<std::uint32_t>(k.b));
  mix(k.c_bits);
  h ^= h >> 29;  // linear probing uses the low bits
  h *= 0xbf58476d1ce4e5b9ULL;
  h ^= h >> 32;
  return static_cast<std::size_t>(h);
}

// Open addressing with linear probing over node indices (−1 = empty), load factor ≤ ½; the key
// of a slot is read from its node (op, a, b, c), so the table holds 4 bytes per slot.
std::int32_t Tape::find(const Key& k) const {
  if (slots_.empty()) return -1;
  const std::size_t mask = slots_.size() - 1;
  for (std::size_t i = KeyHash{}(k) & mask;; i = (i + 1) & mask) {
    const std::int32_t id = slots_[i];
    if (id < 0) return -1;
    const Node& n = nodes_[static_cast<std::size_t>(id)];
    if (n.op == k.op && n.a == k.a && n.b == k.b && std::bit_cast<std::uint64_t>(n.c) == k.c_bits) return id;
  }
}

void Tape::insert(const Key& k, std::int32_t id) {
  if (2 * (num_indexed_ + 1) > slots_.size()) {
    // grow ×2 (first: 1024 slots, enough for a typical model without rehashing) and re-insert
    std::vector<std::int32_t> old = std::move(slots_);
    slots_.assign(old.empty() ? 1024 : 2 * old.size(), -1);
    num_indexed_ = 0;
    for (const std::int32_t o : old) {
      if (o < 0) continue;
      const Node& n = nodes_[static_cast<std::size_t>(o)];
      insert(Key{n.op, n.a, n.b, std::bit_cast<std::uint64_t>(n.c)}, o);
    }
  }
  const std::size_t mask = slots_.size() - 1;
  std::size_t i = KeyHash{}(k) & mask;
  while (slots_[i] >= 0) i = (i + 1) & mask;
  slots_[i] = id;
  ++num_indexed_;
}

std::int32_t Tape::append(const Node& n) {
  if (nodes_.capacity() == 0) nodes_.reserve(512);
  nodes_.push_back(n);
  return static_cast<std::int32_t>(nodes_.size() - 1);
}

Var Tape::input() {
  if (ref_ != nullptr) {
    if (!replay_ok_) return Var::from_node(0);
    const std::int32_t id = replayed_;
    if (static_cast<std::size_t>(id) >= ref_->nodes_.size() || ref_->nodes_[static_cast<std::size_t>(id)].op != Op::input ||
        in_cursor_ >= ref_->inputs_.size() || ref_->inputs_[in_cursor_] != id)
      return Var::from_node(replay_fail());
    ++in_cursor_;
    ++replayed_;
    return Var::from_node(id);
  }
  Node n;
  n.op = Op::input;
  const std::int32_t id = append(n);
  inputs_.push_back(id);
  return Var::from_node(id);
}

void Tape::add_output(const Var& v) {
  const std::int32_t id = v.is_constant() ? constant(v.constant_value()) : v.id();
  if (ref_ != nullptr) {
    if (!replay_ok_) return;
    if (out_cursor_ >= ref_->outputs_.size() || ref_->outputs_[out_cursor_] != id) replay_fail();
    ++out_cursor_;
    return;
  }
  outputs_.push_back(id);
}

std::size_t Tape::num_operations() const {
  std::size_t n = 0;
  for (const Node& node : nodes_)
    if (node.op != Op::input && node.op != Op::constant) ++n;
  return n;
}

bool Tape::same_content(const Tape& o) const {
  if (nodes_.size() != o.nodes_.size() || inputs_ != o.inputs_ || outputs_ != o.outputs_) return false;
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    const Node &x = nodes_[i], &y = o.nodes_[i];
    if (x.op != y.op || x.a != y.a || x.b != y.b || x.aux != y.aux ||
        std::bit_cast<std::uint64_t>(x.c) != std::bit_cast<std::uint64_t>(y.c))
      return false;
  }
  return true;
}

void Tape::clear() {
  nodes_.clear();
  inputs_.clear();
  outputs_.clear();
  slots_.clear();
  num_indexed_ = 0;
  index_stale_ = false;
  log_.clear();
  ref_ = nullptr;
}

void Tape::rebuild_index() {
  slots_.clear();
  num_indexed_ = 0;
  index_stale_ = false;
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    const Node& n = nodes_[i];
    if (n.op == Op::input) continue;
    const Key k{n.op, n.a, n.b, std::bit_cast<std::uint64_t>(n.c)};
    if (find(k) < 0) insert(k, static_cast<std::int32_t>(i));
  }
}

void Tape::set_constants(const std::vector<double>& c) {
  if (c.size() != nodes_.size()) throw std::invalid_argument("Tape::set_constants: one constant per node");
  for (std::size_t i = 0; i < nodes_.size(); ++i) nodes_[i].c = c[i];
  index_stale_ = true;  // the CSE keys contain the constants
}

void Tape::begin_replay(const Tape& ref) {
  ref_ = &ref;
  cursor_ = in_cursor_ = out_cursor_ = 0;
  replayed_ = 0;
  replay_ok_ = true;
  replay_same_c_ = true;
  newc_.assign(ref.nodes_.size(), 0.0);  // keeps its capacity: no allocation once warm
  for (std::size_t i = 0; i < ref.nodes_.size(); ++i)
    if (ref.nodes_[i].op == Op::input) newc_[i] = ref.nodes_[i].c;
}

Tape::ReplayResult Tape::end_replay() {
  const Tape& r = *ref_;
  const bool ok = replay_ok_ && cursor_ == r.log_.size() && static_cast<std::size_t>(replayed_) == r.nodes_.size() &&
                  in_cursor_ == r.inputs_.size() && out_cursor_ == r.outputs_.size();
  ref_ = nullptr;
  if (!ok) return ReplayResult::different;
  return replay_same_c_ ? ReplayResult::identical : ReplayResult::constants_differ;
}

// The call at this position of ref's recording returned node `id`: a new node then (id = the
// next one) must have the call's operation and arguments, its constant is collected; a re-used
// one must also have the call's constant as replayed so far (header comment).
std::int32_t Tape::replay_push(const Key& k) {
  if (!replay_ok_) return 0;
  if (cursor_ >= ref_->log_.size()) return replay_fail();
  const std::int32_t id = ref_->log_[cursor_++];
  const Node& n = ref_->nodes_[static_cast<std::size_t>(id)];
  if (n.op != k.op || n.a != k.a || n.b != k.b) return replay_fail();
  if (id == replayed_) {
    newc_[static_cast<std::size_t>(id)] = std::bit_cast<double>(k.c_bits);
    if (k.c_bits != std::bit_cast<std::uint64_t>(n.c)) replay_same_c_ = false;
    ++replayed_;
    return id;
  }
  if (id < replayed_ && k.c_bits == std::bit_cast<std::uint64_t>(newc_[static_cast<std::size_t>(id)])) return id;
  return replay_fail();
}

std::int32_t Tape::lookup(const Key& k) {
  if (ref_ != nullptr) {
    // nodes [0, replayed_) equal ref's; the builders' keys carry no constant (c = 0), so ref's
    // index finds them even after set_constants() changed other keys
    const std::int32_t id = ref_->find(k);
    return id >= 0 && id < replayed_ ? id : -1;
  }
  if (index_stale_) rebuild_index();
  return find(k);
}

void Tape::set_aux(std::int32_t node, std::int32_t aux) {
  if (ref_ != nullptr) {
    if (replay_ok_ && ref_->nodes_[static_cast<std::size_t>(node)].aux != aux) replay_fail();
    return;
  }
  nodes_[static_cast<std::size_t>(node)].aux = aux;
}

std::int32_t Tape::push(Op op, std::int32_t a, std::int32_t b, double c) {
  // Commutative operations are keyed with ordered arguments so that a·b and b·a are shared.
  if ((op == Op::add || op == Op::mul) && b < a) std::swap(a, b);
  const Key key{op, a, b, std::bit_cast<std::uint64_t>(c)};
  if (ref_ != nullptr) return replay_push(key);
  if (index_stale_) rebuild_index();
  if (const std::int32_t found = find(key); found >= 0) {
    log_.push_back(found);
    return found;
  }
  Node n;
  n.op = op;
  n.a = a;
  n.b = b;
  n.c = c;
  const std::int32_t id = append(n);
  insert(key, id);
  log_.push_back(id);
  return id;
}

std::int32_t Tape::constant(double c) { return push(Op::constant, -1, -1, c); }

std::int32_t Tape::sin_cos(std::int32_t a, bool want_cos) {
  const Key ks{Op::sin, a, -1, 0};
  const std::int32_t found = lookup(ks);
  std::int32_t s = 0, c = 0;
  if (found >= 0) {
    s = found;
    c = nodes()[static_cast<std::size_t>(s)].aux;
  } else {
    s = push(Op::sin, a);
    c = push(Op::cos, a);
    set_aux(s, c);
    set_aux(c, s);
  }
  return want_cos ? c : s;
}

std::int32_t Tape::tan(std::int32_t a) {
  const Key k{Op::tan, a, -1, 0};
  if (const std::int32_t found = lookup(k); found >= 0) return found;
  const std::int32_t t = push(Op::tan, a);
  const std::int32_t q = push(Op::square, t);  // recorded after t: tan[k] needs q[0..k−1] only
  set_aux(t, q);
  return t;
}

std::int32_t Tape::atan(std::int32_t a) {
  const Key k{Op::atan, a, -1, 0};
  if (const std::int32_t found = lookup(k); found >= 0) return found;
  const std::int32_t d = push(Op::shift, push(Op::square, a), -1, 1.0);  // 1 + a²
  const std::int32_t y = push(Op::atan, a);
  set_aux(y, d);
  return y;
}

std::int32_t Tape::atan2(std::int32_t y, std::int32_t x, std::int32_t d) {
  const Key k{Op::atan2, y, x, 0};
  if (const std::int32_t found = lookup(k); found >= 0) return found;
  const std::int32_t th = push(Op::atan2, y, x);
  set_aux(th, d);
  return th;
}

std::int32_t Tape::asin_acos(std::int32_t a, bool want_acos) {
  const Op op = want_acos ? Op::acos : Op::asin;
  const Key k{op, a, -1, 0};
  if (const std::int32_t found = lookup(k); found >= 0) return found;
  const std::int32_t d = push(Op::sqrt, push(Op::rsub, push(Op::square, a), -1, 1.0));  // √(1 − a²)
  const std::int32_t y = push(op, a);
  set_aux(y, d);
  return y;
}

// ---- Var operators ----------------------------------------------------------------------------

namespace {
Var node(std::int32_t id) { return Var::from_node(id); }
Tape& tape() { return detail::active(); }
}  // namespace

Var operator+(const Var& a, const Var& b) {
  if (a.is_constant() && b.is_constant()) return a.constant_value() + b.constant_value();
  if (a.is_constant()) return b + a;
  if (b.is_constant()) {
    if (b.constant_value() == 0.0) return a;
    return node(tape().push(Op::shift, a.id(), -1, b.constant_value()));
  }
  if (a.id() == b.id()) return node(tape().push(Op::scale, a.id(), -1, 2.0));  // x + x = 2x exactly
  return node(tape().push(Op::add, a.id(), b.id()));
}

Var operator-(const Var& a, const Var& b) {
  if (a.is_constant() && b.is_constant()) return a.constant_value() - b.constant_value();
  if (b.is_constant()) {
    if (b.constant_value() == 0.0) return a;
    // x − c and x + (−c) round identically in IEEE arithmetic.
    return node(tape().push(Op::shift, a.id(), -1, -b.constant_value()));
  }
  if (a.is_constant()) {
    if (a.constant_value() == 0.0) return -b;
    return node(tape().push(Op::rsub, b.id(), -1, a.constant_value()));
  }
  return node(tape().push(Op::sub, a.id(), b.id()));
}

Var operator*(const Var& a, const Var& b) {
  if (a.is_constant() && b.is_constant()) return a.constant_value() * b.constant_value();
  if (a.is_constant()) return b * a;
  if (b.is_constant()) {
    const double c = b.constant_value();
    if (c == 1.0) return a;
    if (c == 0.0) return Var(0.0);
    if (c == -1.0) return -a;
    return node(tape().push(Op::scale, a.id(), -1, c));
  }
  if (a.id() == b.id()) return node(tape().push(Op::square, a.id()));
  return node(tape().push(Op::mul, a.id(), b.id()));
}

Var operator/(const Var& a, const Var& b) {
  if (a.is_constant() && b.is_constant()) return a.constant_value() / b.constant_value();
  if (b.is_constant()) {
    const double c = b.constant_value();
    if (c == 1.0) return a;
    if (c == -1.0) return -a;
    return node(tape().push(Op::divc, a.id(), -1, c));
  }
  if (a.is_constant()) {
    if (a.constant_value() == 0.0) return Var(0.0);
    return node(tape().push(Op::rdiv, b.id(), -1, a.constant_value()));
  }
  return node(tape().push(Op::div, a.id(), b.id()));
}

Var operator-(const Var& a) {
  if (a.is_constant()) return -a.constant_value();
  const Node& n = tape().nodes()[static_cast<std::size_t>(a.id())];
  if (n.op == Op::neg) return node(n.a);  // −(−x) = x
  return node(tape().push(Op::neg, a.id()));
}

Var square(const Var& a) {
  if (a.is_constant()) return a.constant_value() * a.constant_value();
  return node(tape().push(Op::square, a.id()));
}

Var sqrt(const Var& a) {
  if (a.is_constant()) return std::sqrt(a.constant_value());
  return node(tape().push(Op::sqrt, a.id()));
}

Var exp(const Var& a) {
  if (a.is_constant()) return std::exp(a.constant_value());
  return node(tape().push(Op::exp, a.id()));
}

Var log(const Var& a) {
  if (a.is_constant()) return std::log(a.constant_value());
  return node(tape().push(Op::log, a.id()));
}

Var sin(const Var& a) {
  if (a.is_constant()) return std::sin(a.constant_value());
  return node(tape().sin_cos(a.id(), false));
}

Var cos(const Var& a) {
  if (a.is_constant()) return std::cos(a.constant_value());
  return node(tape().sin_cos(a.id(), true));
}

Var tan(const Var& a) {
  if (a.is_constant()) return std::tan(a.constant_value());
  return node(tape().tan(a.id()));
}

Var atan(const Var& a) {
  if (a.is_constant()) return std::atan(a.constant_value());
  return node(tape().atan(a.id()));
}

Var atan2(const Var& y, const Var& x) {
  if (y.is_constant() && x.is_constant()) return std::atan2(y.constant_value(), x.constant_value());
  // x² + y² built with the folding operators, so a constant x or y costs nothing.
  const Var d = square(x) + square(y);
  return node(tape().atan2(y.node(), x.node(), d.node()));
}

Var asin(const Var& a) {
  if (a.is_constant()) return std::asin(a.constant_value());
  return node(tape().asin_acos(a.id(), false));
}

Var acos(const Var& a) {
  if (a.is_constant()) return std::acos(a.constant_value());
  return node(tape().asin_acos(a.id(), true));
}

Var pow(const Var& a, double e) {
  if (a.is_constant()) return std::pow(a.constant_value(), e);
  // Small integer exponents as products: exact at a zero base, where the general power
  // recurrence (which divides by a[0]) fails — erratum PT-W2 of docs/model.md §12.
  if (e == 0.0) return Var(1.0);
  if (e == 1.0) return a;
  if (e == 2.0) return square(a);
  if (e == 3.0) return square(a) * a;
  if (e == 4.0) return square(square(a));
  if (e == -1.0) return 1.0 / a;
  if (e == -2.0) return 1.0 / square(a);
  if (e == -3.0) return 1.0 / (square(a) * a);
  if (e == -4.0) return 1.0 / square(square(a));
  if (e == 0.5) return sqrt(a);
  return node(tape().push(Op::pow, a.id(), -1, e));
}

}  // namespace trajopt::taylor
