#pragma once
// Butcher tableaus of the explicit Runge–Kutta methods of docs/model.md §14.
//
// Every tableau is a type with static constexpr members, so a stepper can unroll its stage
// loops at compile time and skip the zero coefficients (`if constexpr (a[i][j] != 0)`):
//   stages, order (of the weights b), order_low (of the embedded weights bhat; 0 = none),
//   c[s], a[s][s] (strictly lower triangular), b[s], bhat[s], name, default_propagated.
//
// All coefficients are rationals p/q with |p|, |q| < 2^53, written as double literals divided
// at compile time: each is therefore the correctly rounded double of the published rational.
// tests/integrators/tableau_test.cpp checks every rooted-tree order condition up to the
// method order (and up to order_low for bhat) in long double.
#include <string_view>

namespace trajopt::integrators::rk {

// Which of the two solutions of an embedded pair is propagated. `high` = local extrapolation
// (the error estimate |x_high − x_low| is then a pessimistic bound of the actual local error).
enum class Propagated { high, low };

// Classical RK4. No embedded solution.
struct RK4 {
  static constexpr std::string_view name = "rk4";
  static constexpr int stages = 4;
  static constexpr int order = 4;
  static constexpr int order_low = 0;
  static constexpr Propagated default_propagated = Propagated::high;
  static constexpr double c[4] = {0.0, 0.5, 0.5, 1.0};
  static constexpr double a[4][4] = {
      {0.0, 0.0, 0.0, 0.0},
      {0.5, 0.0, 0.0, 0.0},
      {0.0, 0.5, 0.0, 0.0},
      {0.0, 0.0, 1.0, 0.0},
  };
  static constexpr double b[4] = {1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0};
  static constexpr double bhat[4] = {1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0};
};

// Fehlberg 4(5), NASA TR R-316 (1969).
// b = 5th-order weights, bhat = 4th-order weights. Fehlberg tuned the pair to propagate the
// 4th-order solution; we propagate the 5th by default (local extrapolation: more accurate per
// step at no cost); Propagated::low gives the classical scheme.
struct RKF45 {
  static constexpr std::string_view name = "rkf45";
  static constexpr int stages = 6;
  static constexpr int order = 5;
  static constexpr int order_low = 4;
  static constexpr Propagated default_propagated = Propagated::high;
  static constexpr double c[6] = {0.0, 1.0 / 4.0, 3.0 / 8.0, 12.0 / 13.0, 1.0, 1.0 / 2.0};
  static constexpr double a[6][6] = {
      {0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
      {1.0 / 4.0, 0.0, 0.0, 0.0, 0.0, 0.0},
      {3.0 / 32.0, 9.0 / 32.0, 0.0, 0.0, 0.0, 0.0},
      {1932.0 / 2197.0, -7200.0 / 2197.0, 7296.0 / 2197.0, 0.0, 0.0, 0.0},
      {439.0 / 216.0, -8.0, 3680.0 / 513.0, -845.0 / 4104.0, 0.0, 0.0},
      {-8.0 / 27.0, 2.0, -3544.0 / 2565.0, 1859.0 / 4104.0, -11.0 / 40.0, 0.0},
  };
  static constexpr double b[6] = {16.0 / 135.0,      0.0,         6656.0 / 12825.0,
                                  28561.0 / 56430.0, -9.0 / 50.0, 2.0 / 55.0};
  static constexpr double bhat[6] = {25.0 / 216.0, 0.0, 1408.0 / 2565.0, 2197.0 / 4104.0,
                                     -1.0 / 5.0,   0.0};
};

// Fehlberg 7(8), 13 stages, NASA TR R-287 (1968), Table X (same rationals as Boost.odeint's
// runge_kutta_fehlberg78). b = 8th-order weights, bhat = 7th-order weights. Fehlberg's scheme
// propagates the 7th-order solution; we propagate the 8th by default (as odeint does; more
// accurate per step); Propagated::low gives the classical scheme. Note c[11] = 0.
struct RKF78 {
  static constexpr std::string_view name = "rkf78";
  static constexpr int stages = 13;
  static constexpr int order = 8;
  static constexpr int order_low = 7;
  static constexpr Propagated default_propagated = Propagated::high;
  static constexpr double c[13] = {0.0,       2.0 / 27.0, 1.0 / 9.0, 1.0 / 6.0, 5.0 / 12.0,
                                   1.0 / 2.0, 5.0 / 6.0,  1.0 / 6.0, 2.0 / 3.0, 1.0 / 3.0,
                                   1.0,       0.0,        1.0};
  static constexpr double a[13][13] = {
      {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0},
      {2.0 / 27.0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0},
      {1.0 / 36.0, 1.0 / 12.0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0},
      {1.0 / 24.0, 0.0, 1.0 / 8.0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0},
      {5.0 / 12.0, 0.0, -25.0 / 16.0, 25.0 / 16.0, 0, 0, 0, 0, 0, 0, 0, 0, 0},
      {1.0 / 20.0, 0.0, 0.0, 1.0 / 4.0, 1.0 / 5.0, 0, 0, 0, 0, 0, 0, 0, 0},
      {-25.0 / 108.0, 0.0, 0.0, 125.0 / 108.0, -65.0 / 27.0, 125.0 / 54.0, 0, 0, 0, 0, 0, 0, 0},
      {31.0 / 300.0, 0.0, 0.0, 0.0, 61.0 / 225.0, -2.0 / 9.0, 13.0 / 900.0, 0, 0, 0, 0, 0, 0},
      {2.0, 0.0, 0.0, -53.0 / 6.0, 704.0 / 45.0, -107.0 / 9.0, 67.0 / 90.0, 3.0, 0, 0, 0, 0, 0},
      {-91.0 / 108.0, 0.0, 0.0, 23.0 / 108.0, -976.0 / 135.0, 311.0 / 54.0, -19.0 / 60.0,
       17.0 / 6.0, -1.0 / 12.0, 0, 0, 0, 0},
      {2383.0 / 4100.0, 0.0, 0.0, -341.0 / 164.0, 4496.0 / 1025.0, -301.0 / 82.0,
       2133.0 / 4100.0, 45.0 / 82.0, 45.0 / 164.0, 18.0 / 41.0, 0, 0, 0},
      {3.0 / 205.0, 0.0, 0.0, 0.0, 0.0, -6.0 / 41.0, -3.0 / 205.0, -3.0 / 41.0, 3.0 / 41.0,
       6.0 / 41.0, 0.0, 0, 0},
      {-1777.0 / 4100.0, 0.0, 0.0, -341.0 / 164.0, 4496.0 / 1025.0, -289.0 / 82.0,
       2193.0 / 4100.0, 51.0 / 82.0, 33.0 / 164.0, 12.0 / 41.0, 0.0, 1.0, 0},
  };
  static constexpr double b[13] = {0.0,         0.0,         0.0,          0.0,         0.0,
                                   34.0 / 105.0, 9.0 / 35.0,  9.0 / 35.0,  9.0 / 280.0,
                                   9.0 / 280.0,  0.0,         41.0 / 840.0, 41.0 / 840.0};
  static constexpr double bhat[13] = {41.0 / 840.0, 0.0,         0.0,         0.0,
                                      0.0,          34.0 / 105.0, 9.0 / 35.0,  9.0 / 35.0,
                                      9.0 / 280.0,  9.0 / 280.0,  41.0 / 840.0, 0.0,
                                      0.0};
};

// RK8(7)13M, Prince & Dormand, J. Comput. Appl. Math. 7 (1981) 67–75 (as in VandenBroeck;
// Tudat's rungeKutta87DormandPrince; NOT Hairer's DOP853). The published coefficients are
// rational approximations (≈18 digits) of the optimised irrational values; the order
// conditions therefore hold to ~1e-18, which the tableau test checks. b = 8th order (the
// propagated solution, by design of the pair: its error constants were minimised for the 8th),
// bhat = 7th order.
// Source note: bhat[0] = 13451932/455176623. At least one public transcription has the
// denominator 455176632, which violates Σ bhat = 1 by 6e-10; the test catches that.
struct DOPRI87 {
  static constexpr std::string_view name = "dopri87";
  static constexpr int stages = 13;
  static constexpr int order = 8;
  static constexpr int order_low = 7;
  static constexpr Propagated default_propagated = Propagated::high;
  static constexpr double c[13] = {0.0,
                                   1.0 / 18.0,
                                   1.0 / 12.0,
                                   1.0 / 8.0,
                                   5.0 / 16.0,
                                   3.0 / 8.0,
                                   59.0 / 400.0,
                                   93.0 / 200.0,
                                   5490023248.0 / 9719169821.0,
                                   13.0 / 20.0,
                                   1201146811.0 / 1299019798.0,
                                   1.0,
                                   1.0};
  static constexpr double a[13][13] = {
      {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0},
      {1.0 / 18.0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0},
      {1.0 / 48.0, 1.0 / 16.0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0},
      {1.0 / 32.0, 0.0, 3.0 / 32.0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0},
      {5.0 / 16.0, 0.0, -75.0 / 64.0, 75.0 / 64.0, 0, 0, 0, 0, 0, 0, 0, 0, 0},
      {3.0 / 80.0, 0.0, 0.0, 3.0 / 16.0, 3.0 / 20.0, 0, 0, 0, 0, 0, 0, 0, 0},
      {29443841.0 / 614563906.0, 0.0, 0.0, 77736538.0 / 692538347.0,
       -28693883.0 / 1125000000.0, 23124283.0 / 1800000000.0, 0, 0, 0, 0, 0, 0, 0},
      {16016141.0 / 946692911.0, 0.0, 0.0, 61564180.0 / 158732637.0, 22789713.0 / 633445777.0,
       545815736.0 / 2771057229.0, -180193667.0 / 1043307555.0, 0, 0, 0, 0, 0, 0},
      {39632708.0 / 573591083.0, 0.0, 0.0, -433636366.0 / 683701615.0,
       -421739975.0 / 2616292301.0, 100302831.0 / 723423059.0, 790204164.0 / 839813087.0,
       800635310.0 / 3783071287.0, 0, 0, 0, 0, 0},
      {246121993.0 / 1340847787.0, 0.0, 0.0, -37695042795.0 / 15268766246.0,
       -309121744.0 / 1061227803.0, -12992083.0 / 490766935.0, 6005943493.0 / 2108947869.0,
       393006217.0 / 1396673457.0, 123872331.0 / 1001029789.0, 0, 0, 0, 0},
      {-1028468189.0 / 846180014.0, 0.0, 0.0, 8478235783.0 / 508512852.0,
       1311729495.0 / 1432422823.0, -10304129995.0 / 1701304382.0,
       -48777925059.0 / 3047939560.0, 15336726248.0 / 1032824649.0,
       -45442868181.0 / 3398467696.0, 3065993473.0 / 597172653.0, 0, 0, 0},
      {185892177.0 / 718116043.0, 0.0, 0.0, -3185094517.0 / 667107341.0,
       -477755414.0 / 1098053517.0, -703635378.0 / 230739211.0, 5731566787.0 / 1027545527.0,
       5232866602.0 / 850066563.0, -4093664535.0 / 808688257.0, 3962137247.0 / 1805957418.0,
       65686358.0 / 487910083.0, 0, 0},
      {403863854.0 / 491063109.0, 0.0, 0.0, -5068492393.0 / 434740067.0,
       -411421997.0 / 543043805.0, 652783627.0 / 914296604.0, 11173962825.0 / 925320556.0,
       -13158990841.0 / 6184727034.0, 3936647629.0 / 1978049680.0, -160528059.0 / 685178525.0,
       248638103.0 / 1413531060.0, 0.0, 0},
  };
  static constexpr double b[13] = {14005451.0 / 335480064.0,
                                   0.0,
                                   0.0,
                                   0.0,
                                   0.0,
                                   -59238493.0 / 1068277825.0,
                                   181606767.0 / 758867731.0,
                                   561292985.0 / 797845732.0,
                                   -1041891430.0 / 1371343529.0,
                                   760417239.0 / 1151165299.0,
                                   118820643.0 / 751138087.0,
                                   -528747749.0 / 2220607170.0,
                                   1.0 / 4.0};
  static constexpr double bhat[13] = {13451932.0 / 455176623.0,
                                      0.0,
                                      0.0,
                                      0.0,
                                      0.0,
                                      -808719846.0 / 976000145.0,
                                      1757004468.0 / 5645159321.0,
                                      656045339.0 / 265891186.0,
                                      -3867574721.0 / 1518517206.0,
                                      465885868.0 / 322736535.0,
                                      53011238.0 / 667516719.0,
                                      2.0 / 45.0,
                                      0.0};
};

}  // namespace trajopt::integrators::rk
