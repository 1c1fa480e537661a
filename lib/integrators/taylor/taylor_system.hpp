#pragma once
// Records a HybridSystem's right-hand side and switching functions into a Taylor tape, once per
// distinct Mode, and keeps the recorded tapes (with their coefficient storage) for reuse.
//
// Tape of mode m: inputs t, x_0..x_{N−1}; outputs dx_0/dt..dx_{N−1}/dt, then g_0..g_{n−1} with
// n = sys.num_switches(m). Everything that is not a function of (t, x) — parameters, the mode's
// own data, table pieces selected by the mode — is folded into constants at record time.
//
// Cache key: the Sys object's address plus the Mode, compared with its operator== if it has
// one, else by its bytes (Mode is trivially copyable), or by `sys.tape_key(m)` (any equality-comparable trivially copyable value) when the
// system provides one — e.g. when Mode has padding or fields that do not change the equations.
// Consequence: a Sys object whose parameters change while a TaylorSystem holds its tapes must be
// followed by clear() or unbind(). Recording allocates; it happens on the first step in each
// mode only.
//
// Reuse across systems (a TaylorSystem that outlives one propagation, thread_tape_cache()):
// unbind() forgets which Sys object each tape belongs to but keeps the tapes. The next lookup of
// a mode replays the model code against each kept unbound tape of the same key (tape.hpp,
// "Replay": the model's calls are checked one by one against those that built the kept tape —
// no hashing, no node storage, no allocation). An identical replay re-uses the tape with its
// program and coefficient storage; a replay that differs only in folded constants (a changed
// parameter, as from one optimiser iterate to the next) writes the new constants into the kept
// tape (TaylorTape::update_constants) and re-uses its program too. So the content of the system
// (parameters, tables, anything folded into constants) is the key, never its address. Anything
// else (a different operation sequence: a new mode structure, a constant that folds away such as
// a factor becoming 1) records the tape afresh, which replaces a kept unbound tape of the same
// key in place, so a chain of changing parameters does not grow the cache.
#include <array>
#include <concepts>
#include <cstring>
#include <memory>
#include <type_traits>
#include <vector>

#include "integrators/taylor/taylor_tape.hpp"
#include "ode/hybrid_system.hpp"

namespace trajopt::taylor {

template <class Sys>
concept HasTapeKey = requires(const Sys& s, const typename Sys::Mode& m) { s.tape_key(m); };

namespace detail {
template <class Sys>
auto tape_key(const Sys& sys, const typename Sys::Mode& m) {
  if constexpr (HasTapeKey<Sys>) return sys.tape_key(m);
  else return m;
}
}  // namespace detail

// Evaluates the model of mode m on `tape` (recording it, or replaying it: tape.hpp).
template <ode::HybridSystem Sys>
void trace(const Sys& sys, const typename Sys::Mode& m, Tape& tape) {
  constexpr int N = Sys::N;
  Recording rec(tape);
  const Var t = tape.input();
  std::array<Var, N> x{}, dx{};
  for (int i = 0; i < N; ++i) x[static_cast<std::size_t>(i)] = tape.input();
  sys.rhs(t, x.data(), dx.data(), m);
  for (const Var& d : dx) tape.add_output(d);
  const int ns = sys.num_switches(m);
  if (ns > 0) {
    std::array<Var, static_cast<std::size_t>(Sys::max_switches > 0 ? Sys::max_switches : 1)> g{};
    sys.switching(t, x.data(), m, g.data());
    for (int i = 0; i < ns; ++i) tape.add_output(g[static_cast<std::size_t>(i)]);
  }
}

// Records the tape of one mode (no caching).
template <ode::HybridSystem Sys>
Tape record_tape(const Sys& sys, const typename Sys::Mode& m) {
  Tape tape;
  trace(sys, m, tape);
  return tape;
}

template <ode::HybridSystem Sys>
class TaylorSystem {
 public:
  using Mode = typename Sys::Mode;
  using Key = decltype(detail::tape_key(std::declval<const Sys&>(), std::declval<const Mode&>()));
  static_assert(std::is_trivially_copyable_v<Mode>, "HybridSystem::Mode must be trivially copyable");
  static_assert(std::is_trivially_copyable_v<Key>, "tape_key() must return a trivially copyable value");

  // At most this many tapes are kept; when full, all are dropped and recording starts over
  // (only a system with very many distinct modes, or Modes with varying padding, gets there).
  static constexpr std::size_t max_cached = 256;

  explicit TaylorSystem(int order = 20) : order_(order) {}

  int order() const { return order_; }
  void set_order(int order) {
    order_ = order;
    for (auto& e : cache_) e->tape.set_order(order);
  }

  // The tape of mode m, recorded on first use. The reference stays valid until clear(),
  // set_order() keeps it (storage is re-allocated), or the cache overflows.
  TaylorTape& tape_for(const Sys& sys, const Mode& m) {
    const Key key = detail::tape_key(sys, m);
    if (last_ < cache_.size() && matches(*cache_[last_], sys, key)) return cache_[last_]->tape;
    for (std::size_t i = 0; i < cache_.size(); ++i) {
      if (matches(*cache_[i], sys, key)) {
        last_ = i;
        return cache_[i]->tape;
      }
    }
    // an unbound tape of the same key that the model replays: re-bind it (see the header)
    std::size_t replace = cache_.size();
    for (std::size_t i = 0; i < cache_.size(); ++i) {
      Entry& e = *cache_[i];
      if (e.sys != nullptr || !same_key(e.key, key)) continue;
      scratch_.begin_replay(e.tape.tape());
      trace(sys, m, scratch_);
      const Tape::ReplayResult r = scratch_.end_replay();
      if (r != Tape::ReplayResult::different) {
        if (r == Tape::ReplayResult::constants_differ) {
          e.tape.update_constants(scratch_.replay_constants());
          ++constant_updates_;
        } else {
          ++reuses_;
        }
        e.sys = &sys;
        last_ = i;
        return e.tape;
      }
      if (replace == cache_.size()) replace = i;
    }
    Tape recorded = record_tape(sys, m);
    ++recordings_;
    if (replace < cache_.size()) {
      Entry& e = *cache_[replace];
      e.sys = &sys;
      e.tape = TaylorTape(std::move(recorded), Sys::N, order_);
      last_ = replace;
      return e.tape;
    }
    if (cache_.size() >= max_cached) cache_.clear();
    auto e = std::make_unique<Entry>(Entry{&sys, key, TaylorTape(std::move(recorded), Sys::N, order_)});
    cache_.push_back(std::move(e));
    last_ = cache_.size() - 1;
    return cache_.back()->tape;
  }

  // Forgets the Sys object of every kept tape (the tapes stay; see the header). Call it before
  // using this TaylorSystem with a Sys object that may have been rebuilt or changed.
  void unbind() {
    for (auto& e : cache_) e->sys = nullptr;
    last_ = 0;
  }

  void clear() {
    cache_.clear();
    last_ = 0;
  }
  std::size_t num_cached() const { return cache_.size(); }
  // Tapes built (recorded and turned into a TaylorTape); re-used identical tapes not counted.
  std::size_t num_recordings() const { return recordings_; }
  // Lookups answered by an identical kept tape after unbind().
  std::size_t num_reuses() const { return reuses_; }
  // Lookups answered by a kept tape after unbind() with new constants written into it.
  std::size_t num_constant_updates() const { return constant_updates_; }

 private:
  struct Entry {
    const Sys* sys;
    Key key;
    TaylorTape tape;
  };
  static bool same_key(const Key& a, const Key& b) {
    if constexpr (std::is_empty_v<Key>) return true;  // e.g. `struct Mode {}`: one mode only
    else if constexpr (std::equality_comparable<Key>) return a == b;
    else return std::memcmp(&a, &b, sizeof(Key)) == 0;
  }
  static bool matches(const Entry& e, const Sys& sys, const Key& key) { return e.sys == &sys && same_key(e.key, key); }

  int order_;
  std::vector<std::unique_ptr<Entry>> cache_;
  std::size_t last_ = 0;
  std::size_t recordings_ = 0;
  std::size_t reuses_ = 0;
  std::size_t constant_updates_ = 0;
  Tape scratch_;  // replays (keeps its buffers: no allocation per lookup once warm)
};

// One TaylorSystem per thread and system type that outlives the propagations (the mission
// layer's with_stepper() lends it to each TSI stepper, TaylorStepper::attach). Not shared between
// threads; `in_use` stops a nested propagation of the same type on the same thread from
// taking it (that one uses the stepper's own TaylorSystem).
template <class Sys>
struct ThreadTapeCache {
  TaylorSystem<Sys> system{20};
  bool in_use = false;
};
template <class Sys>
ThreadTapeCache<Sys>& thread_tape_cache() {
  static thread_local ThreadTapeCache<Sys> cache;
  return cache;
}

}  // namespace trajopt::taylor
