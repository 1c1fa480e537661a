#pragma once
// RFC 4180 CSV: a table builder that formats doubles round-trip (%.17g), and a reader used by
// the golden-output comparison. Writing to disk goes through atomic_file.hpp.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace trajopt::output {

// Formats a double so that reading it back gives the same bits (%.17g); "nan", "inf", "-inf".
std::string format_double(double v);

// Quotes a field if it contains a comma, a double quote, CR or LF (RFC 4180).
std::string quote_field(std::string_view field);

// One CSV document in memory: header row first, then rows of cells.
class CsvTable {
 public:
  explicit CsvTable(std::vector<std::string> header);

  const std::vector<std::string>& header() const { return header_; }
  std::size_t columns() const { return header_.size(); }
  std::size_t rows() const { return rows_; }

  // Row building: add exactly columns() cells, then end_row().
  CsvTable& add(double v);
  CsvTable& add(long long v);
  CsvTable& add(int v) { return add(static_cast<long long>(v)); }
  CsvTable& add(std::string_view s);
  CsvTable& add(const char* s) { return add(std::string_view(s)); }
  void end_row();  // throws std::logic_error if the row has the wrong number of cells

  const std::string& text() const { return text_; }

 private:
  void separator();
  std::vector<std::string> header_;
  std::string text_;
  std::size_t cells_in_row_ = 0;
  std::size_t rows_ = 0;
};

// Two-column key,value table (summary.csv), keys in insertion order.
class KeyValueTable {
 public:
  KeyValueTable& set(std::string_view key, double v);
  KeyValueTable& set(std::string_view key, long long v);
  KeyValueTable& set(std::string_view key, int v) { return set(key, static_cast<long long>(v)); }
  KeyValueTable& set(std::string_view key, std::string_view v);
  KeyValueTable& set(std::string_view key, const char* v) { return set(key, std::string_view(v)); }
  std::string text() const;

 private:
  std::vector<std::pair<std::string, std::string>> entries_;
};

// A parsed CSV document (all cells as strings).
struct CsvDocument {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

// Parses RFC 4180 text; throws std::runtime_error("LINE: message") on malformed input
// (unterminated quote, ragged row).
CsvDocument parse_csv(std::string_view text);

// A hand-written data table (thrust tables, atmosphere tables): one record per line, blank lines
// and lines starting with '#' skipped, CR before LF dropped, cells split at commas outside double
// quotes, each cell trimmed of blanks and its enclosing quotes. No quoted line breaks; the
// records may be ragged (the reader of each table says what it needs).
struct CsvLine {
  int line = 0;  // 1-based line number in the text
  std::vector<std::string> cells;
};
std::vector<CsvLine> csv_lines(std::string_view text);

// The number a whole cell spells (blanks around it allowed, a leading '+', "inf", "nan"), or
// nothing: "1e3x", "", "0x10" are not numbers. Callers decide whether non-finite values are valid.
std::optional<double> parse_number(std::string_view cell);

}  // namespace trajopt::output
