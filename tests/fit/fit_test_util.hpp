#pragma once
// Synthetic Mars-GRAM-like tables for the fit tests and benchmark: the launch curve is the
// Petrovic-T full-precision fit (models::MarsGramFitCoefficients::thesis_fit(), −0.6…320 km every
// 0.01 km, 32 061 rows) plus Gaussian noise of known σ; 8 neighbouring curves (±10° grid) differ
// from it by smooth perturbations of the size of seed Table 7.1/7.3's "data-curves differences".
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "fit/table.hpp"
#include "models/atmosphere.hpp"

namespace trajopt::fit::testing {

inline const models::MarsGramFitCoefficients& seed() {
  static const auto c = models::MarsGramFitCoefficients::thesis_fit();
  return c;
}
inline double horner(const std::vector<double>& c, double x) {
  double p = 0;
  for (std::size_t i = c.size(); i-- > 0;) p = p * x + c[i];
  return p;
}
inline int seed_section(double h_km) {
  int k = 0;
  while (k < 4 && h_km >= seed().temperature_boundaries_km[static_cast<std::size_t>(k)]) ++k;
  return k;
}
inline double seed_temperature(double h_km) { return horner(seed().temperature_coefficients[static_cast<std::size_t>(seed_section(h_km))], h_km); }
inline double seed_log_density(double h_km) { return horner(seed().log_density_coefficients, h_km); }
inline double grid_altitude(int i) { return (-60 + i) / 100.0; }  // exact decimal grid
constexpr int seed_rows = 32061;

struct TableSpec {
  double sigma_t = 0.01;    // K
  double sigma_ln = 1e-3;   // in ln ρ
  bool neighbours = true;
  unsigned seed = 1;
  int rows = seed_rows;
  // Smooth truth instead of the seed temperature (for continuity tests): T = 200 − 0.3 h + 15 sin(h/25).
  bool smooth_temperature = false;
};

inline double truth_temperature(const TableSpec& s, double h) {
  return s.smooth_temperature ? 200.0 - 0.3 * h + 15.0 * std::sin(h / 25.0) : seed_temperature(h);
}

inline FitData make_table(const TableSpec& s) {
  std::mt19937_64 rng(s.seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  FitData d;
  d.file = "synthetic.csv";
  d.has_location = s.neighbours;
  d.latitude_deg = 21.0;
  d.longitude_deg = 74.5;
  for (int i = 0; i < s.rows; ++i) {
    const double h = grid_altitude(i);
    d.altitude_km.push_back(h);
    d.temperature_k.push_back(truth_temperature(s, h) + s.sigma_t * n01(rng));
    d.log_density.push_back(seed_log_density(h) + s.sigma_ln * n01(rng));
    d.density_kgpm3.push_back(std::exp(d.log_density.back()));
    d.line.push_back(i + 2);
  }
  if (!s.neighbours) return d;
  for (int dlat = -10; dlat <= 10; dlat += 10)
    for (int dlon = -10; dlon <= 10; dlon += 10) {
      if (dlat == 0 && dlon == 0) continue;
      FitData::Neighbour nb;
      nb.latitude_deg = 21.0 + dlat;
      nb.longitude_deg = 74.5 + dlon;
      const double a = 0.6 + 0.4 * u01(rng), ph = 6.28 * u01(rng), b = 0.6 + 0.4 * u01(rng), ps = 6.28 * u01(rng);
      for (int i = 0; i < s.rows; ++i) {
        const double h = grid_altitude(i);
        nb.temperature_k.push_back(truth_temperature(s, h) + a * (0.2 + 2.3 * std::min(h, 170.0) / 170.0) * std::sin(h / 15 + ph));
        nb.log_density.push_back(seed_log_density(h) + b * (0.05 + 0.4 * h / 320) * std::cos(h / 20 + ps));
        nb.density_kgpm3.push_back(std::exp(nb.log_density.back()));
      }
      d.neighbours.push_back(std::move(nb));
    }
  return d;
}

inline std::string to_csv(const FitData& d) {
  std::string s = d.has_location ? "latitude_deg,longitude_deg,altitude_km,temperature_k,density_kgpm3\n"
                                 : "altitude_km,temperature_k,density_kgpm3\n";
  auto curve = [&](double lat, double lon, const std::vector<double>& T, const std::vector<double>& r) {
    for (std::size_t i = 0; i < d.rows(); ++i)
      s += d.has_location ? fmt::format("{:g},{:g},{:.2f},{:.17g},{:.17g}\n", lat, lon, d.altitude_km[i], T[i], r[i])
                          : fmt::format("{:.2f},{:.17g},{:.17g}\n", d.altitude_km[i], T[i], r[i]);
  };
  curve(d.latitude_deg, d.longitude_deg, d.temperature_k, d.density_kgpm3);
  for (const auto& n : d.neighbours) curve(n.latitude_deg, n.longitude_deg, n.temperature_k, n.density_kgpm3);
  return s;
}

}  // namespace trajopt::fit::testing
