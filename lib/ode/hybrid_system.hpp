#pragma once
// The contract between models and integrators: a piecewise-smooth ("hybrid") ODE.
//
// A system is smooth inside a *mode* (the selected temperature section, C_D segment, guidance
// phase, burning stage, ...). Mode changes happen only at events, on which every integrator
// stops exactly (docs/model.md §8: never step across a kink):
//   * time events   — known instants (guidance nodes, ignition, burnout, staging, end time);
//   * state events  — zero crossings of switching functions g_i(t, x) (altitude or Mach section
//                     boundaries, apoapsis r·v = 0, ...), located by root finding on the dense
//                     output of the step.
// The right-hand side and the switching functions are templates over the scalar type, so the
// same code serves RK (double) and TSI (taylor::Var traces it into a tape).
#include <array>
#include <concepts>
#include <cstddef>
#include <limits>
#include <string>

namespace trajopt::ode {

inline constexpr double never = std::numeric_limits<double>::infinity();

// One typed fact of an event: what happened (`kind`, the system's own enumeration) with its
// numbers, so that a system whose event text costs more than the event itself (formatted
// numbers) makes the text only when an observer writes it (Sys::describe_event, event_text()).
struct EventFact {
  int kind = 0;
  int i = 0, j = 0;
  double a = 0, b = 0, c = 0, d = 0;
};

// What a system reports after handling an event: ready text (name, detail), or typed facts.
struct EventAction {
  bool terminate = false;  // stop the propagation here (end time, insertion, impact, ...)
  bool record = true;      // write a row in events.csv
  std::string name;        // events.csv `event` column, e.g. "burnout", "staging", "mach_section"
  std::string detail;      // events.csv `detail` column, e.g. "stage 1", "M=1.3 rising"
  // Enough for every fact one instant can raise (an ascent: 8 element groups × jettison, burnout,
  // ignition, plus staging, burnout, ignition, phase, drag_on, end, apoapsis).
  static constexpr int max_facts = 32;
  std::array<EventFact, max_facts> facts{};  // or: the facts, in order (name and detail empty)
  int num_facts = 0;
  void add(const EventFact& f) {
    if (num_facts < max_facts) facts[static_cast<std::size_t>(num_facts++)] = f;
  }
};

// The text of an event: its ready name/detail, or the system's description of its facts
// (void Sys::describe_event(const EventAction&, std::string* name, std::string* detail) const;
// detail may be null: the name only, without formatting any number).
struct EventText {
  std::string name, detail;
};
template <class Sys>
EventText event_text(const Sys& sys, const EventAction& a, bool with_detail = true) {
  if constexpr (requires(std::string* p) { sys.describe_event(a, p, p); }) {
    if (a.num_facts > 0) {
      EventText t;
      sys.describe_event(a, &t.name, with_detail ? &t.detail : nullptr);
      return t;
    }
  }
  return {a.name, with_detail ? a.detail : std::string()};
}

// What each state component is, so per-block absolute tolerances can be applied.
enum class StateKind { position, velocity, mass, other };

// Direction of a zero crossing: +1 rising (g goes − → +), −1 falling.
//
// Required members of a HybridSystem `Sys` (checked by the concept below):
//   static constexpr int N;                  state dimension (ascent: r, v, m → 7)
//   static constexpr int max_switches;       upper bound on switching functions in any mode
//   static constexpr std::array<StateKind, N> state_kinds;
//   using Mode = <trivially copyable struct>;
//   Mode initial_mode(double t, const double* x) const;
//   template <class S> void rhs(const S& t, const S* x, S* dxdt, const Mode& m) const;
//   int num_switches(const Mode& m) const;   number of g_i active in mode m (≤ max_switches)
//   template <class S> void switching(const S& t, const S* x, const Mode& m, S* g) const;
//   double next_time_event(double t, const Mode& m) const;   first time event > t, or `never`
//   EventAction on_time_event(double t, double* x, Mode& m) const;        may jump x (staging)
//   EventAction on_switch(int i, int direction, double t, double* x, Mode& m) const;
// Optional: std::string diverged(double t, const double* x) const — why x cannot be a state of
// the system (e.g. faster than light), "" when it can; the driver ends with status diverged.
template <class Sys>
concept HybridSystem =
    requires(const Sys& s, double t, const double* x, double* xm, double* dx, typename Sys::Mode& m) {
      { Sys::N } -> std::convertible_to<int>;
      { Sys::max_switches } -> std::convertible_to<int>;
      { Sys::state_kinds[0] } -> std::convertible_to<StateKind>;
      { s.initial_mode(t, x) } -> std::same_as<typename Sys::Mode>;
      s.rhs(t, x, dx, m);
      { s.num_switches(m) } -> std::convertible_to<int>;
      s.switching(t, x, m, dx);
      { s.next_time_event(t, m) } -> std::convertible_to<double>;
      { s.on_time_event(t, xm, m) } -> std::same_as<EventAction>;
      { s.on_switch(0, 1, t, xm, m) } -> std::same_as<EventAction>;
    };

}  // namespace trajopt::ode
