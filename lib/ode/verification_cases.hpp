#pragma once
// Configuration builders for the verification cases of docs/model.md §9, shared by tests, scenarios and
// benchmarks. Both fly from the pad at Nili Fossae (21.0° N, 74.5° E, −0.6 km MOLA) with the
// default model (mars_gram_2005_fit, the Whitehead C_D(M), S = 0.091 m², no J2).
#include "models/guidance.hpp"
#include "ode/ascent_config.hpp"
#include "ode/falling_body.hpp"
#include "ode/two_body.hpp"

namespace trajopt::ode::verification {

// V1: one engine 5300 N, Isp 328.6 s, m0 = 227 kg. θ = 90° for t < 10 s; θ = 90° − 1.5°/s (t − 10 s)
// for 10 ≤ t < 30 s; θ = 60° after; ψ = 45°. Propagate to t = 60 s.
inline AscentConfig mav_open_loop() {
  AscentConfig c;
  c.name = "mav_open_loop";
  models::Stage s1;
  s1.name = "1";
  s1.thrust_n = 5300.0;
  s1.isp_s = 328.6;
  s1.inert_mass_kg = 0.0;
  c.stages = {s1};
  c.burns = {{0, 0.0, 60.0}};
  models::GuidancePhase rise;
  rise.name = "vertical_rise";
  rise.start_s = 0.0;
  rise.law = models::SteeringLaw::vertical;
  models::GuidancePhase pitch;
  pitch.name = "pitch_program";
  pitch.start_s = 10.0;
  pitch.law = models::SteeringLaw::angles;
  pitch.elevation = {{10.0, 30.0}, {90.0, 60.0}};
  pitch.azimuth = models::AngleProgram::constant(45.0);
  c.phases = {rise, pitch};
  c.initial_mass_kg = 227.0;
  c.end.end_time_s = 60.0;
  return c;
}

// V2: as V1 until 10 s; then θ = 90° − 1.5°/s (t − 10 s), ψ = 45°, for 10 ≤ t < 70 s (θ = 0° at
// burnout). Stage 1 (5300 N, 328.6 s) burns 0–70 s; at 70 s the mass drops by 25 kg; coast
// 70–480 s; stage 2 (2700 N, 328.6 s) burns 480–530 s along V_G; coast to t = 600 s.
inline AscentConfig mav_two_stage_gravity_turn() {
  AscentConfig c;
  c.name = "mav_two_stage_gravity_turn";
  models::Stage s1, s2;
  s1.name = "1";
  s1.thrust_n = 5300.0;
  s1.isp_s = 328.6;
  s1.inert_mass_kg = 25.0;
  s2.name = "2";
  s2.thrust_n = 2700.0;
  s2.isp_s = 328.6;
  s2.inert_mass_kg = 0.0;  // never separated in V2
  c.stages = {s1, s2};
  c.burns = {{0, 0.0, 70.0}, {1, 480.0, 50.0}};
  c.separations = {{0, 70.0}};
  models::GuidancePhase rise;
  rise.name = "vertical_rise";
  rise.law = models::SteeringLaw::vertical;
  models::GuidancePhase pitch;
  pitch.name = "pitch_program";
  pitch.start_s = 10.0;
  pitch.law = models::SteeringLaw::angles;
  pitch.elevation = {{10.0, 70.0}, {90.0, 0.0}};
  pitch.azimuth = models::AngleProgram::constant(45.0);
  models::GuidancePhase coast;
  coast.name = "coast";
  coast.start_s = 70.0;
  coast.law = models::SteeringLaw::vertical;  // no burn: unused
  models::GuidancePhase turn;
  turn.name = "gravity_turn";
  turn.start_s = 480.0;
  turn.law = models::SteeringLaw::along_ground_velocity;
  models::GuidancePhase final_coast;
  final_coast.name = "final_coast";
  final_coast.start_s = 530.0;
  final_coast.law = models::SteeringLaw::vertical;
  c.phases = {rise, pitch, coast, turn, final_coast};
  c.initial_mass_kg = 227.0;
  c.end.end_time_s = 600.0;
  return c;
}

// Falling body of Petrovic-T Table 8.1: g = 9.81 m/s², from rest, to 25 s.
inline FallingBodyConfig falling_body() {
  FallingBodyConfig c;
  c.gravity_mps2 = 9.81;
  c.end_time_s = 25.0;
  return c;
}

// Kepler: the baseline target orbit (460 × 580 km on the 3396 km sphere, i = 45°).
inline TwoBodyConfig kepler(double periods = 1.0) {
  TwoBodyConfig c;
  const double R = constants::mars::reference_radius;
  const double rp = R + 460e3, ra = R + 580e3;
  c.initial_elements = {0.5 * (rp + ra), (ra - rp) / (ra + rp), 45.0 * constants::deg, 30.0 * constants::deg,
                        40.0 * constants::deg, 0.0};
  const TwoBodySystem probe(c);
  c.end_time_s = periods * probe.period_s();
  return c;
}

}  // namespace trajopt::ode::verification
