#pragma once
// Boost.odeint for independent cross-checks (tests and benchmarks only). Building a controlled
// RKF78 stepper copies its not-yet-initialised scratch state; GCC 12 reports that inside
// Boost's headers (-Wuninitialized at -O2, -Wmaybe-uninitialized at -O3) once inlined into our
// code. The warnings are Boost's, so they are silenced for this include only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#ifndef __clang__
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <boost/numeric/odeint.hpp>
#pragma GCC diagnostic pop
