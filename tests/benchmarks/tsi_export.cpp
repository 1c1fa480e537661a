// The V2 ascent (scenarios/verification/mav_two_stage_gravity_turn.yaml) as data for another
// integrator (scripts/compare-heyoka): the recorded tape of every mode flown (tape.hpp: the
// model's right-hand side as a graph of elementary operations, the same the TSI expands) and
// the segments between the model's kinks — start time, the mode's tape, the state jump at the
// start (staging) — from a TSI propagation at a tight tolerance (order 25, rtol 1e-13). With each
// tape a check point of its mode (the start of its first segment) and the double right-hand side
// there, AscentSystem::rhs<double>, so a reader can verify what it builds from the tape. JSON on
// stdout:
//   {"n": 7, "x0": [...], "t_end": 600, "tapes": [{"inputs": [...], "outputs": [...],
//    "nodes": [["add", a, b, c], ...], "check": {"t": ..., "x": [...], "f": [...]}}, ...],
//    "segments": [{"t0": ..., "tape": i, "jump": [...]}, ...]}
// Node arguments are node indices (−1: none); constants are printed to 17 digits (exact).
//   bench_tsi_export [scenario.yaml]
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "integrators/propagate.hpp"
#include "integrators/taylor/taylor_stepper.hpp"
#include "mission/ascent_from_scenario.hpp"
#include "ode/ascent.hpp"
#include "scenario/load.hpp"

namespace {

using namespace trajopt;
using Sys = ode::AscentSystem;
using State7 = Eigen::Matrix<double, 7, 1>;

void print_doubles(const double* v, int n) {
  std::printf("[");
  for (int i = 0; i < n; ++i) std::printf("%s%.17g", i > 0 ? ", " : "", v[i]);
  std::printf("]");
}

}  // namespace

int main(int argc, char** argv) {
  const std::string path = argc > 1 ? argv[1] : std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/verification/mav_two_stage_gravity_turn.yaml";
  const auto sc = scenario::load_scenario(path, {"integrator.method=tsi"});
  const Sys sys(mission::ascent_config_explicit(sc));
  struct Segment {
    double t0;
    Sys::Mode mode;
    State7 jump, x;  // x: the state at t0 (after the jump)
  };
  struct Rec {
    std::vector<Segment> segments;
    State7 before = State7::Zero();
    void sample(double t, const State7& x, const Sys::Mode& m, integrators::SampleKind k) {
      if (k == integrators::SampleKind::start) segments.push_back({t, m, State7::Zero(), x});
      if (k == integrators::SampleKind::event_before) before = x;
      if (k == integrators::SampleKind::event_after) segments.push_back({t, m, x - before, x});
    }
    void event(const integrators::EventRecord&) {}
  } rec;
  integrators::ToleranceSettings tol;
  tol.rtol = 1e-13;
  taylor::TaylorStepper<Sys> st(tol, {}, {.order = 25});
  integrators::PropagateOptions opt;
  opt.t_end = sys.config().end.end_time_s;
  const auto a = sys.initial_state();
  const auto r = integrators::propagate(sys, st, 0.0, State7(a.data()), opt, rec);
  if (!r.success()) {
    std::fprintf(stderr, "bench_tsi_export: propagation failed: %s\n", r.message.c_str());
    return 1;
  }
  // one tape per distinct tape key, in the order first flown
  std::map<decltype(sys.tape_key(Sys::Mode{})), int> index;
  std::vector<const Segment*> first;  // the first segment of every tape
  std::vector<int> seg_tape;
  for (const Segment& s : rec.segments) {
    const auto [it, added] = index.emplace(sys.tape_key(s.mode), static_cast<int>(first.size()));
    if (added) first.push_back(&s);
    seg_tape.push_back(it->second);
  }
  std::printf("{\"n\": %d, \"x0\": ", Sys::N);
  print_doubles(a.data(), Sys::N);
  std::printf(", \"t_end\": %.17g, \"tapes\": [", opt.t_end);
  for (std::size_t i = 0; i < first.size(); ++i) {
    const taylor::Tape tape = taylor::record_tape(sys, first[i]->mode);
    std::printf("%s\n{\"inputs\": [", i > 0 ? "," : "");
    for (std::size_t j = 0; j < tape.inputs().size(); ++j) std::printf("%s%d", j > 0 ? ", " : "", tape.inputs()[j]);
    std::printf("], \"outputs\": [");
    for (std::size_t j = 0; j < tape.outputs().size(); ++j) std::printf("%s%d", j > 0 ? ", " : "", tape.outputs()[j]);
    std::printf("], \"nodes\": [");
    for (std::size_t j = 0; j < tape.nodes().size(); ++j) {
      const taylor::Node& n = tape.nodes()[j];
      std::printf("%s[\"%s\", %d, %d, %.17g]", j > 0 ? ", " : "", taylor::op_name(n.op), n.a, n.b, n.c);
    }
    State7 f;
    sys.rhs(first[i]->t0, first[i]->x.data(), f.data(), first[i]->mode);
    std::printf("], \"check\": {\"t\": %.17g, \"x\": ", first[i]->t0);
    print_doubles(first[i]->x.data(), Sys::N);
    std::printf(", \"f\": ");
    print_doubles(f.data(), Sys::N);
    std::printf("}}");
  }
  std::printf("],\n\"segments\": [");
  for (std::size_t i = 0; i < rec.segments.size(); ++i) {
    std::printf("%s\n{\"t0\": %.17g, \"tape\": %d, \"jump\": ", i > 0 ? "," : "", rec.segments[i].t0, seg_tape[i]);
    print_doubles(rec.segments[i].jump.data(), Sys::N);
    std::printf("}");
  }
  std::printf("]}\n");
  return 0;
}
