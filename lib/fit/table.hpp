#pragma once
// Tabulated atmosphere profiles for `trajopt fit-atmosphere` (Petrovic-T §7.1.6, §7.2.1).
//
// CSV, RFC 4180-like: `,` separator, `.` decimals, blank lines and lines starting with `#`
// ignored, one HEADER row naming the columns (case-insensitive, any order, extra columns such
// as pressure ignored):
//   altitude_km | altitude_m | height_km     altitude above the MOLA sphere
//   temperature_k                            [K]
//   density_kgpm3 | density_kg_m3            [kg/m³]
//   latitude_deg, longitude_deg              optional, both or neither: several curves
// Rows with the same (latitude, longitude) form one curve (Mars-GRAM writes one height profile
// per run); each curve's altitude must increase strictly in file order, without gaps (a step
// larger than `max_gap_factor` × the curve's median step), every value finite, T > 0, ρ > 0.
// The launch-site curve is the reference; every other curve must use the same altitude grid
// and serves for the thesis's "maximum data-curves difference" criteria.
//
// Every problem throws FitInputError with "FILE:LINE: message" (line 0: the whole file).
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace trajopt::fit {

class FitInputError : public std::runtime_error {
 public:
  FitInputError(std::string file, int line, const std::string& message)
      : std::runtime_error(format(file, line, message)), file_(std::move(file)), line_(line) {}
  static std::string format(const std::string& file, int line, const std::string& message) {
    std::string s = file;
    if (line > 0) s.append(":").append(std::to_string(line));
    s.append(": ").append(message);
    return s;
  }
  const std::string& file() const { return file_; }
  int line() const { return line_; }

 private:
  std::string file_;
  int line_;
};

struct AtmosphereCurve {
  double latitude_deg = 0, longitude_deg = 0;
  std::vector<double> altitude_km, temperature_k, density_kgpm3;
  std::vector<int> line;  // file line of each row
};

struct AtmosphereTable {
  std::string file;
  bool has_location = false;  // latitude/longitude columns present
  std::vector<AtmosphereCurve> curves;  // in order of first appearance
};

struct TableReadOptions {
  double max_gap_factor = 10.0;  // a step > factor × median step is a gap
};

AtmosphereTable read_atmosphere_table(const std::string& path, const TableReadOptions& options = {});
// The same from text already in memory (`file` names it in messages).
AtmosphereTable parse_atmosphere_table(const std::string& text, const std::string& file,
                                       const TableReadOptions& options = {});

// The launch-site curve and its neighbours on a common altitude grid.
struct FitData {
  std::string file;
  bool has_location = false;
  double latitude_deg = 0, longitude_deg = 0;  // of the launch curve
  std::vector<double> altitude_km, temperature_k, density_kgpm3, log_density;
  std::vector<int> line;
  struct Neighbour {
    double latitude_deg = 0, longitude_deg = 0;
    std::vector<double> temperature_k, density_kgpm3, log_density;
  };
  std::vector<Neighbour> neighbours;
  std::size_t rows() const { return altitude_km.size(); }
};

// Selects the launch curve: the one at (latitude, longitude) when given (both or neither), the
// only curve of a single-curve table, otherwise the curve nearest the centre (mean latitude and
// longitude) of all curves — the Mars-GRAM grids of Petrovic-T are ±10° around the site.
FitData select_launch_curve(const AtmosphereTable& table, std::optional<double> latitude_deg = std::nullopt,
                            std::optional<double> longitude_deg = std::nullopt);

}  // namespace trajopt::fit
