#pragma once
// Tracing scalar and expression tape for Taylor series integration (docs/model.md §14).
//
// Evaluating a model template with S = taylor::Var inside a `Recording` appends one node per
// elementary operation to the active `Tape`. The tape is a flat, topologically ordered array:
// every node refers only to earlier nodes, so Taylor coefficients can later be computed order by
// order with one pass over the array per order (taylor_tape.hpp, Jorba & Zou 2005 recurrences).
//
// Recording rules (all decided at record time, so the coefficient passes stay tight):
//  * Constants are folded. A Var built from a double is a *lazy* constant: it carries its value
//    and becomes a constant node only if it reaches an output or an operation that needs a node
//    for it. Any operation whose arguments are all constants is evaluated immediately in double,
//    with the same std:: function the double RHS uses (so the tape reproduces the double RHS).
//  * Var∘double operations get their own cheap node kinds (scale, shift, c − x, x / c, c / x)
//    instead of generic products/quotients with a constant series. Identities x·1, x+0, x/1,
//    x·(−1) are folded; x·0 folds to the constant 0 (the model's NaN/Inf propagation through a
//    zero factor is not reproduced — state non-finiteness is still caught by the engine).
//  * Common subexpressions are shared: a node (op, args, constant) that already exists is
//    returned instead of appended (hash-consing). x·x becomes square(x), x + x becomes 2·x.
//  * sin and cos of the same argument are always recorded as a pair (their recurrences need each
//    other); tan(x) records square(tan x) right after it (tan' = (1 + tan²)·x'); atan, atan2,
//    asin, acos record their derivative denominators (1 + x², x² + y², √(1 − x²)) before them.
//  * pow(x, n) for integer |n| ≤ 4 is expanded into squares/products (and one reciprocal for
//    n < 0), pow(x, ±0.5) into sqrt: the general power recurrence divides by the base, so a base
//    that is exactly 0 (an altitude crossing 0 km, erratum PT-W2 of docs/model.md §12) must not use it.
//  * No comparisons exist on Var: piecewise models choose their piece through the Mode, outside
//    the traced code (ode/hybrid_system.hpp).
//
// Replay (used by taylor_system.hpp to re-use a kept tape without recording it again): a tape
// logs the result of every push() while it records. A tape put in replay mode against such a
// `ref` records nothing; each call of the model is checked against the call at the same position
// of ref's recording — same operation, same arguments, a new node exactly where ref created one,
// an existing node exactly where ref re-used one (and then with the same constant), the same
// inputs and outputs. If every call matches, a fresh recording would have produced ref's nodes
// except possibly for the folded constants, which the replay collects (replay_constants()):
// end_replay() says identical, constants_differ (ref with those constants is a tape of the new
// model: every node computes the same function of its arguments) or different. It is sound
// because the calls are deterministic: equal call sequences give equal tapes.
//
// Var is a handle valid only for the tape that was active when it was created; the active tape is
// a thread_local pointer set by the RAII `Recording` guard (nestable; restores the previous one).
#include <cstdint>
#include <vector>

namespace trajopt::taylor {

enum class Op : std::uint8_t {
  constant,  // value c
  input,     // t or a state component; coefficients are set by the engine
  add,       // a + b
  sub,       // a − b
  mul,       // a · b
  div,       // a / b
  neg,       // −a
  scale,     // a · c
  shift,     // a + c
  rsub,      // c − a
  divc,      // a / c
  rdiv,      // c / a
  square,    // a²
  sqrt,      // √a
  pow,       // a^c (real c)
  exp,       // e^a
  log,       // ln a
  sin,       // sin a; aux = the paired cos node
  cos,       // cos a; aux = the paired sin node
  tan,       // tan a; aux = square(tan a), recorded right after
  atan,      // atan a; aux = 1 + a²
  atan2,     // atan2(a, b) = atan2(y, x); aux = x² + y²
  asin,      // asin a; aux = √(1 − a²)
  acos,      // acos a; aux = √(1 − a²)
};

const char* op_name(Op op);

struct Node {
  Op op = Op::constant;
  std::int32_t a = -1;    // first argument (node index)
  std::int32_t b = -1;    // second argument (binary ops)
  std::int32_t aux = -1;  // helper node (see Op)
  double c = 0.0;         // constant operand / value
};

class Var;

class Tape {
 public:
  // A new input node. The Taylor engine expects the inputs in the order t, x_0, …, x_{N−1}.
  Var input();
  // Marks v as the next output (dx/dt components first, then observed functions g_i).
  void add_output(const Var& v);

  // (in replay mode: the nodes of the reference tape, of which those already replayed are valid)
  const std::vector<Node>& nodes() const { return ref_ != nullptr ? ref_->nodes_ : nodes_; }
  const std::vector<std::int32_t>& inputs() const { return inputs_; }
  const std::vector<std::int32_t>& outputs() const { return outputs_; }
  std::size_t size() const { return nodes_.size(); }
  // Number of nodes that cost work per Taylor order (everything except inputs and constants).
  std::size_t num_operations() const;
  void clear();
  // Same nodes (op, arguments, aux, constant bit for bit), inputs and outputs: the two tapes
  // define the same functions with the same folded constants.
  bool same_content(const Tape& o) const;

  // Low-level construction (used by the Var operators). Returns an existing identical node
  // when there is one (common-subexpression reuse); `aux` nodes are created by the builders.
  std::int32_t push(Op op, std::int32_t a, std::int32_t b = -1, double c = 0.0);
  std::int32_t constant(double c);

  // Replay mode (header comment). `ref` must outlive the replay and not change during it.
  enum class ReplayResult { identical, constants_differ, different };
  void begin_replay(const Tape& ref);
  ReplayResult end_replay();  // leaves replay mode
  bool replaying() const { return ref_ != nullptr; }
  // After a replay: the constant of every node of ref as the replayed model folded it.
  const std::vector<double>& replay_constants() const { return newc_; }
  // Replaces the constant of every node (c[i] for node i); the operations and arguments stay.
  void set_constants(const std::vector<double>& c);

  // The builders of the paired / auxiliary-node operations.
  std::int32_t sin_cos(std::int32_t a, bool want_cos);
  std::int32_t tan(std::int32_t a);
  std::int32_t atan(std::int32_t a);
  std::int32_t atan2(std::int32_t y, std::int32_t x, std::int32_t d);  // d = x² + y²
  std::int32_t asin_acos(std::int32_t a, bool want_acos);

 private:
  struct Key {
    Op op;
    std::int32_t a, b;
    std::uint64_t c_bits;
    bool operator==(const Key&) const = default;
  };
  struct KeyHash {
    std::size_t operator()(const Key& k) const noexcept;
  };
  std::int32_t append(const Node& n);
  std::int32_t find(const Key& k) const;  // node index or −1
  void insert(const Key& k, std::int32_t id);
  void rebuild_index();
  void set_aux(std::int32_t node, std::int32_t aux);
  std::int32_t replay_push(const Key& k);
  std::int32_t lookup(const Key& k);  // find() for the builders, in either mode
  std::int32_t replay_fail() {
    replay_ok_ = false;
    return 0;
  }

  std::vector<Node> nodes_;
  std::vector<std::int32_t> inputs_;
  std::vector<std::int32_t> outputs_;
  std::vector<std::int32_t> slots_;  // hash-consing index (tape.cpp)
  std::size_t num_indexed_ = 0;
  bool index_stale_ = false;       // set_constants() changed keys: rebuild before the next lookup
  std::vector<std::int32_t> log_;  // result of every push(), in call order
  // replay state
  const Tape* ref_ = nullptr;
  std::size_t cursor_ = 0, in_cursor_ = 0, out_cursor_ = 0;
  std::int32_t replayed_ = 0;  // nodes of ref replayed so far
  bool replay_ok_ = true, replay_same_c_ = true;
  std::vector<double> newc_;
};

namespace detail {
inline thread_local Tape* active_tape = nullptr;
Tape& active();  // the active tape; throws std::logic_error outside a Recording
}  // namespace detail

// RAII: makes `tape` the active tape of this thread for the guard's lifetime.
class Recording {
 public:
  explicit Recording(Tape& tape) : previous_(detail::active_tape) { detail::active_tape = &tape; }
  ~Recording() { detail::active_tape = previous_; }
  Recording(const Recording&) = delete;
  Recording& operator=(const Recording&) = delete;

 private:
  Tape* previous_;
};

// The tracing scalar: either a constant (id < 0, value in `value`) or a node of the active tape.
class Var {
 public:
  Var() = default;  // the constant 0 (Vec3<Var> value-initialises its members)
  Var(double c) : value_(c) {}  // NOLINT(google-explicit-constructor): models mix doubles in

  bool is_constant() const { return id_ < 0; }
  double constant_value() const { return value_; }  // meaningful only if is_constant()
  std::int32_t id() const { return id_; }           // node index, −1 for a lazy constant
  // The node index, materialising a lazy constant in the active tape.
  std::int32_t node() const { return id_ >= 0 ? id_ : detail::active().constant(value_); }

  static Var from_node(std::int32_t id) {
    Var v;
    v.id_ = id;
    return v;
  }

  Var& operator+=(const Var& o);
  Var& operator-=(const Var& o);
  Var& operator*=(const Var& o);
  Var& operator/=(const Var& o);

 private:
  double value_ = 0.0;
  std::int32_t id_ = -1;
};

// Arithmetic. Var op double and double op Var go through the implicit conversion (a lazy
// constant), and are folded into scale/shift/rsub/divc/rdiv nodes.
Var operator+(const Var& a, const Var& b);
Var operator-(const Var& a, const Var& b);
Var operator*(const Var& a, const Var& b);
Var operator/(const Var& a, const Var& b);
Var operator-(const Var& a);
inline Var operator+(const Var& a) { return a; }

// Elementary functions, found by argument-dependent lookup from trajopt::sm (core/scalar.hpp).
Var sqrt(const Var& a);
Var exp(const Var& a);
Var log(const Var& a);
Var sin(const Var& a);
Var cos(const Var& a);
Var tan(const Var& a);
Var atan(const Var& a);
Var atan2(const Var& y, const Var& x);
Var asin(const Var& a);
Var acos(const Var& a);
Var pow(const Var& a, double exponent);
Var square(const Var& a);

inline Var& Var::operator+=(const Var& o) { return *this = *this + o; }
inline Var& Var::operator-=(const Var& o) { return *this = *this - o; }
inline Var& Var::operator*=(const Var& o) { return *this = *this * o; }
inline Var& Var::operator/=(const Var& o) { return *this = *this / o; }

}  // namespace trajopt::taylor
