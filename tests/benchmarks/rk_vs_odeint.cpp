// Our RKF7(8) (rk::RKF78Stepper through the event-aware driver) against Boost.odeint's
// controlled runge_kutta_fehlberg78 on the SAME right-hand side, in one process
// (docs/performance.md §6). Cases:
//   kepler_100  ode::TwoBodySystem of scenarios/verification/kepler_100.yaml (100 periods)
//   v2          ode::AscentSystem of mav_two_stage_gravity_turn (V2, 600 s)
// at rtol 1e-10 and 1e-12, every absolute tolerance 1e-9 (position, velocity and mass alike,
// because odeint has a single eps_abs; at these magnitudes the relative part dominates).
//
// Error norms (as close as the two libraries allow; both are max norms over the components):
//   ours   |e_i| / (atol + rtol·max(|x_i|, |x_new_i|))
//   odeint |e_i| / (atol + rtol·(|x_i| + h·|f_i|))        (default_error_checker, a_x = a_dxdt = 1)
// The controllers differ too (odeint grows h only when err < 0.5, by err^(−1/8); ours by
// 0.9·err^(−1/8) within [0.2, 5]), so step counts differ: time per step is reported as well.
//
// odeint on V2: it integrates each interval between the scenario's scheduled instants (burn
// start/end, phase starts, guidance nodes, staging — inputs, not located), exactly as
// tests/verification/ascent_verification_test.cpp does. The schedule part of the mode is that of
// the interval (computed once per interval); the state-dependent sections (atmosphere section
// from the altitude, C_D segment from the Mach number) are chosen from the state at every call,
// and odeint's error control steps across those kinks. Cases for ours:
//   v2_same_ode    that very ODE (KinkCrossingAscent below): the like-for-like stepper comparison
//   v2_events      every section crossing located as a state event to 1e-12 s (what `trajopt
//                  propagate` does; default location: crossings predicted so that a step ends
//                  near them, Newton on the trajectory from the step end)
//   v2_ev_bracket  the same with the previous location (bracket_root() on state_at() re-steps)
// The v2_events* rows are timed against odeint on the kink-crossing ODE (it has no event
// location), so they compare the cost of a more accurate answer.
//
// Output: the usual Google Benchmark table (time per propagation, steps, rhs counters), then a
// ratio table from interleaved runs (ours, odeint, ours, odeint, …; thread CPU time; median of
// --ratio_repeats=N pairs, default 15) so both sides see the same machine state, with the final
// position error of each (Kepler: analytic; V2: our DOPRI8(7) at 1e-14 with located events).
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>
// Boost.odeint's RKF78 copies its uninitialised scratch state when a controlled stepper is
// built; GCC 12 flags that inside Boost's headers once inlined here.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <boost/numeric/odeint.hpp>

#include "integrators/propagate.hpp"
#include "integrators/rk/steppers.hpp"
#include "mission/ascent_from_scenario.hpp"
#include "mission/simple_systems.hpp"
#include "ode/ascent.hpp"
#include "ode/two_body.hpp"
#include "scenario/load.hpp"

namespace {

using namespace trajopt;
namespace oi = boost::numeric::odeint;

constexpr double atol_all = 1e-9;

double thread_cpu() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

scenario::Scenario load(const char* name) {
  return scenario::load_scenario(std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/verification/" + name + ".yaml");
}

struct RunStats {
  long long steps = 0, rejected = 0, rhs = 0;
  double x0 = 0;  // first final-state component (keeps the work observable)
  std::array<double, 3> r{};  // final position
};

template <class X>
std::array<double, 3> head3(const X& x) {
  return {x[0], x[1], x[2]};
}

// ---- ours ----------------------------------------------------------------------------------
template <class Sys>
RunStats run_ours(const Sys& sys, const Eigen::Matrix<double, Sys::N, 1>& x0, double t_end, double rtol,
                  bool newton_events = true) {
  integrators::ToleranceSettings tol;
  tol.rtol = rtol;
  tol.atol_position_m = tol.atol_velocity_mps = tol.atol_mass_kg = tol.atol_other = atol_all;
  integrators::StepControl ctl;
  ctl.initial_step_s = 1.0;
  integrators::rk::RKF78Stepper<Sys> st(tol, ctl);
  integrators::PropagateOptions opt;
  opt.t_end = t_end;
  opt.initial_step_s = 1.0;
  opt.newton_event_location = newton_events;
  const auto r = integrators::propagate(sys, st, 0.0, x0, opt);
  if (!r.success()) {
    std::fprintf(stderr, "ours failed: %s\n", r.message.c_str());
    std::abort();
  }
  return {r.counters.steps, r.counters.rejected_steps, r.counters.rhs_evaluations, r.x[0], head3(r.x)};
}

// ---- odeint --------------------------------------------------------------------------------
RunStats run_odeint_kepler(const ode::TwoBodySystem& sys, double t_end, double rtol) {
  using Arr = std::array<double, 6>;
  Arr x = sys.initial_state();
  long long calls = 0;
  const ode::TwoBodySystem::Mode mode{};
  auto rhs = [&](const Arr& xs, Arr& dx, double t) {
    ++calls;
    sys.rhs(t, xs.data(), dx.data(), mode);
  };
  const auto steps = oi::integrate_adaptive(oi::make_controlled<oi::runge_kutta_fehlberg78<Arr>>(atol_all, rtol), rhs, x,
                                            0.0, t_end, 1.0);
  return {static_cast<long long>(steps), 0, calls, x[0], head3(x)};
}

RunStats run_odeint_ascent(const ode::AscentSystem& sys, double rtol) {
  using Arr = std::array<double, 7>;
  std::vector<double> cuts = sys.time_events();
  const double t_end = sys.config().end.end_time_s;
  cuts.push_back(t_end);
  std::sort(cuts.begin(), cuts.end());
  Arr x = sys.initial_state();
  double t = 0.0;
  long long calls = 0, steps = 0;
  for (double tc : cuts) {
    if (!(tc > t) || tc > t_end) continue;
    const auto mode0 = sys.initial_mode(0.5 * (t + tc), x.data());
    auto rhs = [&](const Arr& xs, Arr& dx, double ts) {
      ++calls;
      auto mode = mode0;
      mode.atmosphere_section = sys.atmosphere().section_at(sys.altitude(xs.data()));
      if (mode.drag_on) mode.cd_segment = sys.drag_coefficient().segment_at(sys.mach_number(xs.data(), mode.atmosphere_section));
      sys.rhs(ts, xs.data(), dx.data(), mode);
    };
    steps += static_cast<long long>(
        oi::integrate_adaptive(oi::make_controlled<oi::runge_kutta_fehlberg78<Arr>>(atol_all, rtol), rhs, x, t, tc, 1.0));
    t = tc;
    for (const auto& sep : sys.config().separations)
      if (sep.time_s == tc) x[6] -= sys.config().stages[static_cast<std::size_t>(sep.stage)].inert_mass_kg;
  }
  return {steps, 0, calls, x[0], head3(x)};
}

// ---- V2 in odeint's formulation, for our stepper -----------------------------------------
// Exactly the ODE odeint integrates: intervals between the scheduled instants (time events,
// staging applied at the cut), schedule part of the mode fixed per interval, atmosphere section
// and C_D segment chosen from the state at every RHS call, no switching functions (the error
// control steps across those kinks). Our RKF7(8) through our driver on this system is the
// like-for-like stepper comparison.
struct KinkCrossingAscent {
  static constexpr int N = 7;
  static constexpr int max_switches = 0;
  static constexpr std::array<ode::StateKind, N> state_kinds = ode::AscentSystem::state_kinds;
  struct Mode {
    ode::AscentMode base;
    int interval = 0;  // index of the cut that ends the current interval
  };
  const ode::AscentSystem* sys = nullptr;
  std::vector<double> cuts;  // increasing, last = end time

  explicit KinkCrossingAscent(const ode::AscentSystem& s) : sys(&s) {
    const double t_end = s.config().end.end_time_s;
    for (double c : s.time_events())
      if (c > 0.0 && c < t_end) cuts.push_back(c);
    cuts.push_back(t_end);
  }
  Mode mode_for(int interval, double t0, const double* x) const {
    Mode m;
    m.interval = interval;
    m.base = sys->initial_mode(0.5 * (t0 + cuts[static_cast<std::size_t>(interval)]), x);
    return m;
  }
  Mode initial_mode(double t, const double* x) const { return mode_for(0, t, x); }
  template <class S>
  void rhs(const S& t, const S* x, S* dx, const Mode& m) const {
    auto mode = m.base;
    mode.atmosphere_section = sys->atmosphere().section_at(sys->altitude(x));
    if (mode.drag_on) mode.cd_segment = sys->drag_coefficient().segment_at(sys->mach_number(x, mode.atmosphere_section));
    sys->rhs(t, x, dx, mode);
  }
  int num_switches(const Mode&) const { return 0; }
  template <class S>
  void switching(const S&, const S*, const Mode&, S*) const {}
  double next_time_event(double, const Mode& m) const { return cuts[static_cast<std::size_t>(m.interval)]; }
  ode::EventAction on_time_event(double, double* x, Mode& m) const {
    const double tc = cuts[static_cast<std::size_t>(m.interval)];
    for (const auto& sep : sys->config().separations)
      if (sep.time_s == tc) x[6] -= sys->config().stages[static_cast<std::size_t>(sep.stage)].inert_mass_kg;
    if (m.interval + 1 >= static_cast<int>(cuts.size())) return {true, false, "end", ""};
    m = mode_for(m.interval + 1, tc, x);
    return {false, false, "", ""};
  }
  ode::EventAction on_switch(int, int, double, double*, Mode&) const { return {false, false, "", ""}; }
};
static_assert(ode::HybridSystem<KinkCrossingAscent>);

// ---- cases ---------------------------------------------------------------------------------
struct Cases {
  ode::TwoBodySystem kepler;
  Eigen::Matrix<double, 6, 1> kepler_x0;
  double kepler_t_end = 0;
  ode::AscentSystem v2;
  Eigen::Matrix<double, 7, 1> v2_x0;
  double v2_t_end = 0;
  KinkCrossingAscent v2_kinks{v2};

  Cases()
      : kepler(mission::two_body_config(load("kepler_100"))),
        v2(mission::ascent_config_explicit(load("mav_two_stage_gravity_turn"))) {
    const auto k = kepler.initial_state();
    for (int i = 0; i < 6; ++i) kepler_x0[i] = k[static_cast<std::size_t>(i)];
    kepler_t_end = kepler.config().end_time_s;
    const auto a = v2.initial_state();
    for (int i = 0; i < 7; ++i) v2_x0[i] = a[static_cast<std::size_t>(i)];
    v2_t_end = v2.config().end.end_time_s;
  }
};

const Cases& cases() {
  static const Cases c;
  return c;
}

// v2_events: the driver's default event location (predicted crossings, Newton from step ends);
// v2_ev_bracket: the same with PropagateOptions::newton_event_location = false (bracket_root()
// on state_at() re-steps), for comparison.
enum class Case { kepler, v2_same_ode, v2_events, v2_ev_bracket };
constexpr Case all_cases[] = {Case::kepler, Case::v2_same_ode, Case::v2_events, Case::v2_ev_bracket};

const char* case_name(Case c) {
  switch (c) {
    case Case::kepler: return "kepler_100";
    case Case::v2_same_ode: return "v2_same_ode";
    case Case::v2_events: return "v2_events";
    default: return "v2_ev_bracket";
  }
}
enum class Impl { ours, odeint };

RunStats run(Case c, Impl impl, double rtol) {
  const Cases& k = cases();
  if (c == Case::kepler)
    return impl == Impl::ours ? run_ours(k.kepler, k.kepler_x0, k.kepler_t_end, rtol) : run_odeint_kepler(k.kepler, k.kepler_t_end, rtol);
  if (impl == Impl::odeint) return run_odeint_ascent(k.v2, rtol);
  if (c == Case::v2_same_ode) return run_ours(k.v2_kinks, k.v2_x0, k.v2_t_end, rtol);
  return run_ours(k.v2, k.v2_x0, k.v2_t_end, rtol, c == Case::v2_events);
}

void bm(benchmark::State& state, Case c, Impl impl, double rtol) {
  RunStats s;
  for (auto _ : state) {
    s = run(c, impl, rtol);
    benchmark::DoNotOptimize(s.x0);
  }
  state.counters["steps"] = static_cast<double>(s.steps);
  state.counters["rejected"] = static_cast<double>(s.rejected);
  state.counters["rhs"] = static_cast<double>(s.rhs);
  state.counters["ns_per_rhs"] = benchmark::Counter(static_cast<double>(s.rhs) * static_cast<double>(state.iterations()),
                                                    benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Final-position references: Kepler — the analytic solution; V2 — our DOPRI8(7) with every
// section crossing located, rtol 1e-14 (the hybrid ODE both formulations approximate).
std::array<double, 3> reference_position(Case c) {
  const Cases& k = cases();
  if (c == Case::kepler) {
    const auto e = k.kepler.analytic_state(k.kepler_t_end);
    return {e.r.x, e.r.y, e.r.z};
  }
  integrators::ToleranceSettings tol;
  tol.rtol = 1e-14;
  tol.atol_position_m = 1e-9;
  tol.atol_velocity_mps = tol.atol_mass_kg = 1e-12;
  integrators::rk::DOPRI87Stepper<ode::AscentSystem> st(tol);
  integrators::PropagateOptions opt;
  opt.t_end = k.v2_t_end;
  return head3(integrators::propagate(k.v2, st, 0.0, k.v2_x0, opt).x);
}

double distance(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

void ratio_table(int repeats) {
  std::printf("\nInterleaved thread-CPU timing (median of %d pairs, warm-up pair excluded)\n", repeats);
  std::printf("%-13s %-6s %12s %12s %8s %8s %8s %8s %8s %10s %10s\n", "case", "rtol", "ours_ms", "odeint_ms", "ratio",
              "steps_o", "steps_b", "rhs_o", "rhs_b", "err_o_m", "err_b_m");
  for (Case c : all_cases)
    for (double rtol : {1e-10, 1e-12}) {
      std::vector<double> to, tb;
      RunStats so, sb;
      for (int i = -1; i < repeats; ++i) {
        double t0 = thread_cpu();
        so = run(c, Impl::ours, rtol);
        const double d_o = thread_cpu() - t0;
        t0 = thread_cpu();
        sb = run(c, Impl::odeint, rtol);
        const double d_b = thread_cpu() - t0;
        if (i >= 0) {
          to.push_back(d_o);
          tb.push_back(d_b);
        }
      }
      const double mo = median(to), mb = median(tb);
      const auto ref = reference_position(c);
      std::printf("%-13s %-6.0e %12.4f %12.4f %8.3f %8lld %8lld %8lld %8lld %10.2e %10.2e\n", case_name(c), rtol,
                  1e3 * mo, 1e3 * mb, mo / mb, so.steps, sb.steps, so.rhs, sb.rhs, distance(so.r, ref), distance(sb.r, ref));
    }
}

}  // namespace

int main(int argc, char** argv) {
  int ratio_repeats = 15;
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    if (std::strncmp(argv[i], "--ratio_repeats=", 16) == 0) ratio_repeats = std::atoi(argv[i] + 16);
    else args.push_back(argv[i]);
  }
  int n = static_cast<int>(args.size());
  for (Case c : all_cases)
    for (double rtol : {1e-10, 1e-12})
      for (Impl impl : {Impl::ours, Impl::odeint}) {
        const std::string name = std::string(case_name(c)) + "/" +
                                 (impl == Impl::ours ? "ours_rkf78" : "odeint_rkf78") + "/rtol=" + (rtol == 1e-10 ? "1e-10" : "1e-12");
        benchmark::RegisterBenchmark(name.c_str(), bm, c, impl, rtol)->Unit(benchmark::kMillisecond);
      }
  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  if (ratio_repeats > 0) ratio_table(ratio_repeats);
  return 0;
}
