#include "fit/table.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include "output/csv.hpp"

namespace trajopt::fit {
namespace {

std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

enum Col { altitude, temperature, density, latitude, longitude, n_cols };
const char* col_name(int c) {
  static const char* names[] = {"altitude_km", "temperature_k", "density_kgpm3", "latitude_deg", "longitude_deg"};
  return names[c];
}

double median_step(const std::vector<double>& h) {
  std::vector<double> d;
  d.reserve(h.size());
  for (std::size_t i = 1; i < h.size(); ++i) d.push_back(h[i] - h[i - 1]);
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

std::string where(const AtmosphereCurve& c, bool has_location) {
  return has_location ? fmt::format(" (curve at latitude {:g}, longitude {:g})", c.latitude_deg, c.longitude_deg) : "";
}

}  // namespace

AtmosphereTable parse_atmosphere_table(const std::string& text, const std::string& file, const TableReadOptions& options) {
  AtmosphereTable t;
  t.file = file;
  if (const auto zero = text.find('\0'); zero != std::string::npos)
    throw FitInputError(file, 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(zero), '\n')),
                        "binary data, not a CSV table");
  int col[n_cols] = {-1, -1, -1, -1, -1};
  double altitude_scale = 1.0;  // to km
  std::size_t ncells = 0;
  bool header = false;
  std::map<std::pair<double, double>, std::size_t> index;
  for (const output::CsvLine& record : output::csv_lines(text)) {
    const int lineno = record.line;
    const std::vector<std::string>& cells = record.cells;
    if (!header) {
      if (output::parse_number(cells[0]))
        throw FitInputError(file, lineno,
                            "a header row is required, e.g. altitude_km,temperature_k,density_kgpm3[,latitude_deg,longitude_deg]");
      for (std::size_t i = 0; i < cells.size(); ++i) {
        const std::string n = lower(cells[i]);
        int c = -1;
        if (n == "altitude_km" || n == "height_km" || n == "h_km") c = altitude;
        if (n == "altitude_m" || n == "height_m") c = altitude, altitude_scale = 1e-3;
        if (n == "temperature_k") c = temperature;
        if (n == "density_kgpm3" || n == "density_kg_m3") c = density;
        if (n == "latitude_deg") c = latitude;
        if (n == "longitude_deg") c = longitude;
        if (c < 0) continue;
        if (col[c] >= 0) throw FitInputError(file, lineno, fmt::format("column '{}' appears twice", cells[i]));
        col[c] = static_cast<int>(i);
      }
      for (int c = 0; c < 3; ++c)
        if (col[c] < 0) throw FitInputError(file, lineno, fmt::format("missing column '{}' (header: {})", col_name(c), fmt::join(cells, ",")));
      if ((col[latitude] < 0) != (col[longitude] < 0))
        throw FitInputError(file, lineno, "latitude_deg and longitude_deg must both be present or both absent");
      t.has_location = col[latitude] >= 0;
      ncells = cells.size();
      header = true;
      continue;
    }
    if (cells.size() != ncells)
      throw FitInputError(file, lineno, fmt::format("{} cells, the header has {}", cells.size(), ncells));
    double v[n_cols] = {0, 0, 0, 0, 0};
    for (int c = 0; c < n_cols; ++c) {
      if (col[c] < 0) continue;
      const std::string& s = cells[static_cast<std::size_t>(col[c])];
      if (s.empty()) throw FitInputError(file, lineno, fmt::format("empty value in column '{}'", col_name(c)));
      const std::optional<double> number = output::parse_number(s);
      if (!number) throw FitInputError(file, lineno, fmt::format("column '{}': not a number: '{}'", col_name(c), s));
      v[c] = *number;
      if (!std::isfinite(v[c])) throw FitInputError(file, lineno, fmt::format("column '{}': not a finite number: '{}'", col_name(c), s));
    }
    if (!(v[temperature] > 0)) throw FitInputError(file, lineno, fmt::format("temperature_k must be > 0, found {}", cells[static_cast<std::size_t>(col[temperature])]));
    if (!(v[density] > 0)) throw FitInputError(file, lineno, fmt::format("density_kgpm3 must be > 0, found {}", cells[static_cast<std::size_t>(col[density])]));
    const auto key = std::make_pair(v[latitude], v[longitude]);
    auto it = index.find(key);
    if (it == index.end()) {
      it = index.emplace(key, t.curves.size()).first;
      t.curves.push_back({});
      t.curves.back().latitude_deg = v[latitude];
      t.curves.back().longitude_deg = v[longitude];
    }
    AtmosphereCurve& c = t.curves[it->second];
    const double h = v[altitude] * altitude_scale;
    if (!c.altitude_km.empty() && !(h > c.altitude_km.back()))
      throw FitInputError(file, lineno,
                          fmt::format("altitude {} km does not increase (line {} of this curve has {} km){}", h,
                                      c.line.back(), c.altitude_km.back(), where(c, t.has_location)));
    c.altitude_km.push_back(h);
    c.temperature_k.push_back(v[temperature]);
    c.density_kgpm3.push_back(v[density]);
    c.line.push_back(lineno);
  }
  if (!header) throw FitInputError(file, 0, "empty table (no header row)");
  if (t.curves.empty()) throw FitInputError(file, 0, "no data rows");
  for (const auto& c : t.curves) {
    if (c.altitude_km.size() < 3)
      throw FitInputError(file, c.line.front(), fmt::format("a curve needs at least 3 rows, found {}{}", c.altitude_km.size(), where(c, t.has_location)));
    const double med = median_step(c.altitude_km);
    for (std::size_t i = 1; i < c.altitude_km.size(); ++i) {
      const double d = c.altitude_km[i] - c.altitude_km[i - 1];
      if (d > options.max_gap_factor * med)
        throw FitInputError(file, c.line[i],
                            fmt::format("gap in altitude: {} km after {} km (line {}), a step of {} km against a median step of {} km{}",
                                        c.altitude_km[i], c.altitude_km[i - 1], c.line[i - 1], d, med, where(c, t.has_location)));
    }
  }
  return t;
}

AtmosphereTable read_atmosphere_table(const std::string& path, const TableReadOptions& options) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw FitInputError(path, 0, "cannot open the table");
  std::ostringstream ss;
  ss << f.rdbuf();
  return parse_atmosphere_table(ss.str(), path, options);
}

FitData select_launch_curve(const AtmosphereTable& t, std::optional<double> lat, std::optional<double> lon) {
  if (lat.has_value() != lon.has_value()) throw FitInputError(t.file, 0, "give both --latitude and --longitude, or neither");
  if (lat && !t.has_location) throw FitInputError(t.file, 0, "--latitude/--longitude given, but the table has no latitude_deg/longitude_deg columns");
  std::size_t sel = 0;
  if (lat) {
    bool found = false;
    std::string avail;
    for (std::size_t i = 0; i < t.curves.size(); ++i) {
      const auto& c = t.curves[i];
      if (std::abs(c.latitude_deg - *lat) <= 1e-9 && std::abs(c.longitude_deg - *lon) <= 1e-9) sel = i, found = true;
      if (i < 12) avail += fmt::format("{}({:g}, {:g})", i ? ", " : "", c.latitude_deg, c.longitude_deg);
    }
    if (!found) throw FitInputError(t.file, 0, fmt::format("no curve at latitude {:g}, longitude {:g}; curves: {}{}", *lat, *lon, avail, t.curves.size() > 12 ? ", ..." : ""));
  } else if (t.curves.size() > 1) {
    double mlat = 0, mlon = 0;
    for (const auto& c : t.curves) mlat += c.latitude_deg, mlon += c.longitude_deg;
    mlat /= static_cast<double>(t.curves.size());
    mlon /= static_cast<double>(t.curves.size());
    double best = 1e300;
    for (std::size_t i = 0; i < t.curves.size(); ++i) {
      const double d = std::hypot(t.curves[i].latitude_deg - mlat, t.curves[i].longitude_deg - mlon);
      if (d < best) best = d, sel = i;
    }
  }
  const auto& L = t.curves[sel];
  FitData d;
  d.file = t.file;
  d.has_location = t.has_location;
  d.latitude_deg = L.latitude_deg;
  d.longitude_deg = L.longitude_deg;
  d.altitude_km = L.altitude_km;
  d.temperature_k = L.temperature_k;
  d.density_kgpm3 = L.density_kgpm3;
  d.line = L.line;
  for (double r : d.density_kgpm3) d.log_density.push_back(std::log(r));
  for (std::size_t i = 0; i < t.curves.size(); ++i) {
    if (i == sel) continue;
    const auto& c = t.curves[i];
    if (c.altitude_km.size() != L.altitude_km.size())
      throw FitInputError(t.file, c.line.front(),
                          fmt::format("curve at latitude {:g}, longitude {:g} has {} rows, the launch curve ({:g}, {:g}) has {}: all curves must share one altitude grid",
                                      c.latitude_deg, c.longitude_deg, c.altitude_km.size(), L.latitude_deg, L.longitude_deg, L.altitude_km.size()));
    for (std::size_t k = 0; k < c.altitude_km.size(); ++k)
      if (std::abs(c.altitude_km[k] - L.altitude_km[k]) > 1e-9 * (1 + std::abs(L.altitude_km[k])))
        throw FitInputError(t.file, c.line[k],
                            fmt::format("altitude {} km differs from the launch curve's {} km (line {}): all curves must share one altitude grid",
                                        c.altitude_km[k], L.altitude_km[k], L.line[k]));
    FitData::Neighbour n;
    n.latitude_deg = c.latitude_deg;
    n.longitude_deg = c.longitude_deg;
    n.temperature_k = c.temperature_k;
    n.density_kgpm3 = c.density_kgpm3;
    for (double r : c.density_kgpm3) n.log_density.push_back(std::log(r));
    d.neighbours.push_back(std::move(n));
  }
  return d;
}

}  // namespace trajopt::fit
