#pragma once
// Atmospheres (docs/model.md §4): temperature T(h) and density ρ(h) as piecewise
// smooth functions of the altitude h = |r| − R [m], split into *sections*. Inside a section
// both are smooth (polynomials in a scaled altitude, density as exp(polynomial)); the section is
// chosen outside the traced code (the ODE's Mode) and every section boundary is a switching
// surface h = b_k.
//
//   mars_gram_2005_fit  T: 5 sections (boundaries 5.04, 35.53, 75.07, 170.05 km MOLA), density
//                       exp(poly10) — FULL-precision coefficients (docs/model.md §4.1,
//                       erratum PT-E9: the thesis's 3-decimal tables are unusable). The fit is only
//                       valid up to 320 km (ln ρ has its minimum at 320.3 km); above 320 km
//                       ρ = ρ(320)·exp(−(h − 320)/H), H = 25 km, T = 136.5 K. Six sections.
//   exponential         ρ = ρ0 exp(−(h − h_ref)/H), constant T; one section.
//   tabulated           knots (h_i, T_i, ρ_i); monotone cubic Hermite (Fritsch–Carlson) on T and
//                       ln ρ, C1 in h; each knot is a boundary. Outside the table T is held at
//                       the end value and ln ρ continues linearly with the end slope.
//   none                vacuum: ρ = 0 everywhere, one section, no temperature.
// Ambient pressure p(h) (docs/model.md §4.6), for the back-pressure loss of a nozzle: the
// exponential model's p = p_ref exp(−(h − h_ref)/H); the fit's ideal-gas p = ρ R* T; a table's
// optional pressure column (monotone cubic Hermite on ln p); none p = 0. A table without the
// column has no pressure (has_pressure() false).
// An exponential atmosphere without a temperature (temperature_k = 0) has no speed of sound
// either: has_speed_of_sound() is false and Mach is undefined (a C_D(M) table cannot be used).
//
// All polynomials are evaluated with Horner's rule in S (erratum PT-W2: no pow of a base that can
// be zero, h passes through 0 km MOLA during the ascent).
#include <cmath>
#include <limits>
#include <span>
#include <stdexcept>
#include <vector>

#include "core/constants.hpp"
#include "core/scalar.hpp"

namespace trajopt::models {

enum class AtmosphereKind { mars_gram_2005_fit, exponential, tabulated, none };

// Coefficients of the Petrovic-T fit: h in km MOLA, T in K, ρ in kg/m³; p0 first.
struct MarsGramFitCoefficients {
  std::vector<double> temperature_boundaries_km;            // n−1 section boundaries
  std::vector<std::vector<double>> temperature_coefficients;  // n sections, p0, p1, ...
  std::vector<double> log_density_coefficients;              // ln ρ = Σ p_i h^i
  double upper_limit_km = 320.0;       // validity limit of the fit (an altitude event)
  double scale_height_above_km = 25.0;  // continuation above the limit
  double temperature_above_k = 136.5;

  // Full-precision values from the author's celestialBody.h (docs/model.md §4.1).
  static MarsGramFitCoefficients thesis_fit() {
    MarsGramFitCoefficients c;
    c.temperature_boundaries_km = {5.04, 35.53, 75.07, 170.05};
    c.temperature_coefficients = {
        {1.941652034325321e2, 3.415126502921027},
        {2.220519114287426e2, -2.129543575042308, 5.776725906697e-3},
        {-1.166700024356974e4, 1.407033824881397e3, -68.293490289773885, 1.732604336852450,
         -2.4282109172326e-2, 1.785414835183911e-4, -5.388211105876920e-7},
        {2.235938205082397e5, -1.522453634203182e4, 4.473778178802255e2, -7.404992496139436,
         7.5523662530184e-2, -4.862260819979541e-4, 1.930903736685301e-6, -4.327597099336157e-9,
         4.194150230099975e-12},
        {136.5},
    };
    c.log_density_coefficients = {-4.172119763435839,     -0.096179484326282,     1.413771036602e-3,
                                  -9.603504536940288e-5,  2.272923177465556e-6,   -2.883775814622154e-8,
                                  2.145912177247706e-10,  -9.620258504409526e-13, 2.558809216119519e-15,
                                  -3.724118893425651e-18, 2.287447109373264e-21};
    return c;
  }
};

struct ExponentialAtmosphereParams {
  double density_kgpm3 = 0.020;     // at the reference altitude (fact-sheet surface value)
  double scale_height_m = 11.1e3;   // Petrovic-LS §3.2
  double reference_altitude_m = 0.0;
  double temperature_k = 210.0;     // constant; used for the speed of sound only (0: none)
  // Pressure at the reference altitude [Pa]; p(h) = pressure_pa · ρ(h)/ρ0. Default: hydrostatic
  // p = ρ0 g H with the Mars surface gravity μ/R² (the scenario layer uses its own body).
  double pressure_pa = density_kgpm3 * constants::mars::mu / (constants::mars::reference_radius * constants::mars::reference_radius) *
                       scale_height_m;
};

struct AtmosphereTable {
  std::vector<double> altitude_m, temperature_k, density_kgpm3;  // strictly increasing altitude
  std::vector<double> pressure_pa;  // optional (empty: no pressure); > 0 where given
};

struct AtmosphereConfig {
  AtmosphereKind kind = AtmosphereKind::mars_gram_2005_fit;
  MarsGramFitCoefficients fit = MarsGramFitCoefficients::thesis_fit();
  ExponentialAtmosphereParams exponential;
  AtmosphereTable table;
  double adiabatic_index = constants::mars::adiabatic_index;            // γ = 1.35
  double specific_gas_constant = constants::mars::specific_gas_constant;  // R* = 8.3144598/0.04334
};

namespace detail {
template <class S>
S horner(const std::vector<double>& c, const S& u) {
  if constexpr (requires { S::chain(0.0, 0.0, u); }) {
    // A dual argument: the polynomial and its slope in double, then one chain rule, instead of
    // every Horner step in dual arithmetic.
    double p = c.back(), dp = 0.0;
    for (std::size_t i = c.size() - 1; i-- > 0;) {
      dp = dp * u.v + p;
      p = p * u.v + c[i];
    }
    return S::chain(p, dp, u);
  }
  S p = S(c.back());
  for (std::size_t i = c.size() - 1; i-- > 0;) p = p * u + c[i];
  return p;
}
inline double horner(const std::vector<double>& c, double u) {
  double p = c.back();
  for (std::size_t i = c.size() - 1; i-- > 0;) p = p * u + c[i];
  return p;
}
}  // namespace detail

class Atmosphere {
 public:
  Atmosphere() : Atmosphere(AtmosphereConfig{}) {}
  explicit Atmosphere(const AtmosphereConfig& cfg)
      : gamma_r_(cfg.adiabatic_index * cfg.specific_gas_constant), gas_r_(cfg.specific_gas_constant) {
    if (!(cfg.adiabatic_index > 0) || !(cfg.specific_gas_constant > 0))
      throw std::invalid_argument("atmosphere: adiabatic index and gas constant must be > 0");
    switch (cfg.kind) {
      case AtmosphereKind::mars_gram_2005_fit: build_fit(cfg.fit); break;
      case AtmosphereKind::exponential: build_exponential(cfg.exponential); break;
      case AtmosphereKind::tabulated: build_table(cfg.table); break;
      case AtmosphereKind::none:
        vacuum_ = true;
        has_temperature_ = false;
        pressure_ = PressureForm::zero;
        sections_.push_back({0.0, 1.0, {0.0}, {0.0}, {}});
        break;
    }
  }

  // False for `none`: density() is 0 everywhere.
  bool has_density() const { return !vacuum_; }
  // False for `none` and an exponential atmosphere without temperature: no Mach number.
  bool has_speed_of_sound() const { return has_temperature_; }
  // False only for a table without a pressure column: pressure() is then undefined.
  bool has_pressure() const { return pressure_ != PressureForm::unavailable; }

  int num_sections() const { return static_cast<int>(sections_.size()); }
  // Boundaries b_1 < … < b_{n−1} [m]; section k is [b_k, b_{k+1}) with b_0 = −∞, b_n = +∞.
  std::span<const double> boundaries_m() const { return boundaries_; }
  int section_at(double h_m) const {
    int k = 0;
    while (k < static_cast<int>(boundaries_.size()) && h_m >= boundaries_[k]) ++k;
    return k;
  }
  double lower_boundary_m(int sec) const {
    return sec <= 0 ? -std::numeric_limits<double>::infinity() : boundaries_[sec - 1];
  }
  double upper_boundary_m(int sec) const {
    return sec >= static_cast<int>(boundaries_.size()) ? std::numeric_limits<double>::infinity() : boundaries_[sec];
  }

  template <class S>
  S temperature(const S& h_m, int sec) const {
    const Section& s = sections_[sec];
    if (s.temperature.size() == 1) return S(s.temperature[0]);
    return detail::horner(s.temperature, (h_m - s.offset_m) * s.scale);
  }
  template <class S>
  S log_density(const S& h_m, int sec) const {
    const Section& s = sections_[sec];
    return detail::horner(s.log_density, (h_m - s.offset_m) * s.scale);
  }
  template <class S>
  S density(const S& h_m, int sec) const {
    if (vacuum_) return S(0.0);
    return sm::exp(log_density(h_m, sec));
  }
  // Ambient pressure [Pa] (0 in vacuum; requires has_pressure()).
  template <class S>
  S pressure(const S& h_m, int sec) const {
    switch (pressure_) {
      case PressureForm::zero: return S(0.0);
      case PressureForm::ideal_gas: return gas_r_ * temperature(h_m, sec) * density(h_m, sec);
      case PressureForm::log_polynomial: {
        const Section& s = sections_[sec];
        return sm::exp(detail::horner(s.log_pressure, (h_m - s.offset_m) * s.scale));
      }
      case PressureForm::unavailable: break;
    }
    throw std::logic_error("atmosphere: no pressure (a table without a pressure column)");
  }
  // a² = γ R* T and a = sqrt(γ R* T) (docs/model.md §4.5).
  template <class S>
  S speed_of_sound_squared(const S& h_m, int sec) const {
    return gamma_r_ * temperature(h_m, sec);
  }
  template <class S>
  S speed_of_sound(const S& h_m, int sec) const {
    return sm::sqrt(speed_of_sound_squared(h_m, sec));
  }
  double gamma_r() const { return gamma_r_; }

 private:
  struct Section {
    double offset_m = 0, scale = 1;       // polynomial variable u = (h − offset)·scale
    std::vector<double> temperature;      // in u
    std::vector<double> log_density;      // in u
    std::vector<double> log_pressure;     // in u (PressureForm::log_polynomial only)
  };
  enum class PressureForm { zero, ideal_gas, log_polynomial, unavailable };

  void build_fit(const MarsGramFitCoefficients& c) {
    if (c.temperature_coefficients.size() != c.temperature_boundaries_km.size() + 1 ||
        c.log_density_coefficients.empty())
      throw std::invalid_argument("mars_gram_2005_fit: need one temperature polynomial per section");
    for (std::size_t i = 1; i < c.temperature_boundaries_km.size(); ++i)
      if (!(c.temperature_boundaries_km[i] > c.temperature_boundaries_km[i - 1]))
        throw std::invalid_argument("mars_gram_2005_fit: boundaries must increase");
    for (std::size_t i = 0; i < c.temperature_coefficients.size(); ++i) {
      if (c.temperature_coefficients[i].empty()) throw std::invalid_argument("mars_gram_2005_fit: empty polynomial");
      sections_.push_back({0.0, 1e-3, c.temperature_coefficients[i], c.log_density_coefficients, {}});
    }
    for (double b : c.temperature_boundaries_km) boundaries_.push_back(b * 1e3);
    if ((!c.temperature_boundaries_km.empty() && !(c.upper_limit_km > c.temperature_boundaries_km.back())) || !(c.scale_height_above_km > 0))
      throw std::invalid_argument("mars_gram_2005_fit: upper limit must lie above the last boundary");
    // Above the validity limit: ln ρ = ln ρ(limit) − (h − limit)/H in u = (h − limit) km.
    const double ln_rho_limit = detail::horner(c.log_density_coefficients, c.upper_limit_km);
    boundaries_.push_back(c.upper_limit_km * 1e3);
    sections_.push_back({c.upper_limit_km * 1e3, 1e-3, {c.temperature_above_k}, {ln_rho_limit, -1.0 / c.scale_height_above_km}, {}});
    pressure_ = PressureForm::ideal_gas;  // the fit gives T and ρ: p = ρ R* T
  }

  void build_exponential(const ExponentialAtmosphereParams& p) {
    if (!(p.density_kgpm3 > 0) || !(p.scale_height_m > 0) || !(p.temperature_k >= 0) || !(p.pressure_pa > 0))
      throw std::invalid_argument("exponential atmosphere: density, scale height and pressure must be > 0, temperature >= 0");
    has_temperature_ = p.temperature_k > 0;
    pressure_ = PressureForm::log_polynomial;
    sections_.push_back({p.reference_altitude_m, 1.0 / p.scale_height_m, {p.temperature_k}, {std::log(p.density_kgpm3), -1.0},
                         {std::log(p.pressure_pa), -1.0}});
  }

  // Fritsch–Carlson monotone slopes (PCHIP interior formula, one-sided secants at the ends).
  static std::vector<double> pchip_slopes(const std::vector<double>& x, const std::vector<double>& y) {
    const std::size_t n = x.size();
    std::vector<double> d(n - 1), m(n);
    for (std::size_t i = 0; i + 1 < n; ++i) d[i] = (y[i + 1] - y[i]) / (x[i + 1] - x[i]);
    m[0] = d[0];
    m[n - 1] = d[n - 2];
    for (std::size_t i = 1; i + 1 < n; ++i) {
      if (d[i - 1] * d[i] <= 0) {
        m[i] = 0;
      } else {
        const double h0 = x[i] - x[i - 1], h1 = x[i + 1] - x[i];
        const double w1 = 2 * h1 + h0, w2 = h1 + 2 * h0;
        m[i] = (w1 + w2) / (w1 / d[i - 1] + w2 / d[i]);
      }
    }
    return m;
  }

  void build_table(const AtmosphereTable& t) {
    const std::size_t n = t.altitude_m.size();
    if (n < 2 || t.temperature_k.size() != n || t.density_kgpm3.size() != n)
      throw std::invalid_argument("tabulated atmosphere: need ≥ 2 rows of altitude, temperature, density");
    std::vector<double> lr(n);
    for (std::size_t i = 0; i < n; ++i) {
      if (i > 0 && !(t.altitude_m[i] > t.altitude_m[i - 1]))
        throw std::invalid_argument("tabulated atmosphere: altitude must increase strictly");
      if (!(t.temperature_k[i] > 0) || !(t.density_kgpm3[i] > 0))
        throw std::invalid_argument("tabulated atmosphere: temperature and density must be > 0");
      lr[i] = std::log(t.density_kgpm3[i]);
    }
    const bool with_p = !t.pressure_pa.empty();
    if (with_p && t.pressure_pa.size() != n) throw std::invalid_argument("tabulated atmosphere: pressure column needs one value per row");
    std::vector<double> lp(with_p ? n : 0);
    for (std::size_t i = 0; i < lp.size(); ++i) {
      if (!(t.pressure_pa[i] > 0)) throw std::invalid_argument("tabulated atmosphere: pressure must be > 0");
      lp[i] = std::log(t.pressure_pa[i]);
    }
    pressure_ = with_p ? PressureForm::log_polynomial : PressureForm::unavailable;
    const auto mt = pchip_slopes(t.altitude_m, t.temperature_k);
    const auto ml = pchip_slopes(t.altitude_m, lr);
    const auto mp = with_p ? pchip_slopes(t.altitude_m, lp) : std::vector<double>{};
    // Below the table: T constant, ln ρ (and ln p) linear with the end slope (u in metres).
    auto linear = [&](std::size_t i) { return with_p ? std::vector<double>{lp[i], mp[i]} : std::vector<double>{}; };
    sections_.push_back({t.altitude_m[0], 1.0, {t.temperature_k[0]}, {lr[0], ml[0]}, linear(0)});
    for (std::size_t i = 0; i + 1 < n; ++i) {
      const double dh = t.altitude_m[i + 1] - t.altitude_m[i];
      sections_.push_back({t.altitude_m[i], 1.0 / dh, hermite(t.temperature_k[i], t.temperature_k[i + 1], mt[i] * dh, mt[i + 1] * dh),
                           hermite(lr[i], lr[i + 1], ml[i] * dh, ml[i + 1] * dh),
                           with_p ? hermite(lp[i], lp[i + 1], mp[i] * dh, mp[i + 1] * dh) : std::vector<double>{}});
    }
    sections_.push_back({t.altitude_m[n - 1], 1.0, {t.temperature_k[n - 1]}, {lr[n - 1], ml[n - 1]}, linear(n - 1)});
    boundaries_ = t.altitude_m;
  }
  // Cubic Hermite on s ∈ [0, 1] with end values y0, y1 and end derivatives (d/ds) m0, m1.
  static std::vector<double> hermite(double y0, double y1, double m0, double m1) {
    return {y0, m0, 3 * (y1 - y0) - 2 * m0 - m1, 2 * (y0 - y1) + m0 + m1};
  }

  double gamma_r_, gas_r_;
  bool vacuum_ = false, has_temperature_ = true;
  PressureForm pressure_ = PressureForm::unavailable;
  std::vector<Section> sections_;
  std::vector<double> boundaries_;
};

// Dynamic pressure q = ½ ρ V_G².
template <class S>
S dynamic_pressure(const S& density, const S& ground_speed_squared) {
  return 0.5 * density * ground_speed_squared;
}

}  // namespace trajopt::models
