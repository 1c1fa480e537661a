#include "output/csv.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <stdexcept>

#include "core/text.hpp"

namespace trajopt::output {

std::string format_double(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt::format("{:.17g}", v);
}

std::string quote_field(std::string_view field) {
  if (field.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(field);
  std::string out = "\"";
  for (char c : field) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
  return out;
}

CsvTable::CsvTable(std::vector<std::string> header) : header_(std::move(header)) {
  for (std::size_t i = 0; i < header_.size(); ++i) {
    if (i) text_ += ',';
    text_ += quote_field(header_[i]);
  }
  text_ += "\r\n";
}

void CsvTable::separator() {
  if (cells_in_row_ >= header_.size())
    throw std::logic_error("CsvTable: too many cells in a row for header '" + header_.front() + "'");
  if (cells_in_row_ > 0) text_ += ',';
  ++cells_in_row_;
}

CsvTable& CsvTable::add(double v) {
  separator();
  text_ += format_double(v);
  return *this;
}

CsvTable& CsvTable::add(long long v) {
  separator();
  text_ += fmt::format("{}", v);
  return *this;
}

CsvTable& CsvTable::add(std::string_view s) {
  separator();
  text_ += quote_field(s);
  return *this;
}

void CsvTable::end_row() {
  if (cells_in_row_ != header_.size())
    throw std::logic_error(fmt::format("CsvTable: row has {} cells, header has {}", cells_in_row_,
                                       header_.size()));
  text_ += "\r\n";
  cells_in_row_ = 0;
  ++rows_;
}

KeyValueTable& KeyValueTable::set(std::string_view key, double v) {
  return set(key, std::string_view(format_double(v)));
}
KeyValueTable& KeyValueTable::set(std::string_view key, long long v) {
  return set(key, std::string_view(fmt::format("{}", v)));
}
KeyValueTable& KeyValueTable::set(std::string_view key, std::string_view v) {
  for (auto& [k, value] : entries_)
    if (k == key) {
      value = std::string(v);
      return *this;
    }
  entries_.emplace_back(std::string(key), std::string(v));
  return *this;
}

std::string KeyValueTable::text() const {
  CsvTable t({"key", "value"});
  for (const auto& [k, v] : entries_) {
    t.add(std::string_view(k)).add(std::string_view(v));
    t.end_row();
  }
  return t.text();
}

CsvDocument parse_csv(std::string_view text) {
  CsvDocument doc;
  std::vector<std::string> row;
  std::string cell;
  bool in_quotes = false, cell_started = false, any = false;
  std::size_t line = 1, row_line = 1;
  auto end_cell = [&] {
    row.push_back(std::move(cell));
    cell.clear();
    cell_started = false;
  };
  auto end_row = [&] {
    end_cell();
    if (doc.header.empty() && doc.rows.empty() && !any) {
      doc.header = std::move(row);
    } else {
      if (row.size() != doc.header.size())
        throw std::runtime_error(fmt::format("{}: row has {} fields, header has {}", row_line,
                                             row.size(), doc.header.size()));
      doc.rows.push_back(std::move(row));
    }
    any = true;
    row.clear();
    row_line = line;
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_quotes) {
      if (c == '"') {
        if (i + 1 < text.size() && text[i + 1] == '"') {
          cell += '"';
          ++i;
        } else {
          in_quotes = false;
        }
      } else {
        if (c == '\n') ++line;
        cell += c;
      }
      continue;
    }
    if (c == '"' && !cell_started) {
      in_quotes = cell_started = true;
    } else if (c == ',') {
      end_cell();
    } else if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') {
      continue;  // CRLF: handled at the '\n'
    } else if (c == '\n') {
      ++line;
      end_row();
    } else {
      cell += c;
      cell_started = true;
    }
  }
  if (in_quotes) throw std::runtime_error(fmt::format("{}: unterminated quoted field", row_line));
  if (!row.empty() || !cell.empty() || cell_started) end_row();  // last line without newline
  return doc;
}

namespace {

std::string_view trim_blanks(std::string_view s) { return trim_view(s, " \t\f\v"); }

std::string unquote(std::string_view s) {
  s = trim_blanks(s);
  if (s.size() >= 2 && s.front() == '"' && s.back() == '"') s = s.substr(1, s.size() - 2);
  return std::string(s);
}

}  // namespace

std::vector<CsvLine> csv_lines(std::string_view text) {
  std::vector<CsvLine> out;
  int lineno = 0;
  while (!text.empty()) {
    const auto nl = text.find('\n');
    std::string_view line = text.substr(0, nl);
    text = nl == std::string_view::npos ? std::string_view{} : text.substr(nl + 1);
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const std::string_view t = trim_blanks(line);
    if (t.empty() || t.front() == '#') continue;
    CsvLine r;
    r.line = lineno;
    bool quoted = false;
    std::size_t start = 0;
    for (std::size_t i = 0; i <= line.size(); ++i) {
      if (i < line.size() && line[i] == '"') quoted = !quoted;
      if (i == line.size() || (line[i] == ',' && !quoted)) {
        r.cells.push_back(unquote(line.substr(start, i - start)));
        start = i + 1;
      }
    }
    out.push_back(std::move(r));
  }
  return out;
}

std::optional<double> parse_number(std::string_view cell) {
  std::string_view s = trim_blanks(cell);
  if (!s.empty() && s.front() == '+') {
    s.remove_prefix(1);
    if (!s.empty() && (s.front() == '+' || s.front() == '-')) return std::nullopt;  // "+-1"
  }
  double v = 0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v, std::chars_format::general);
  if (ec != std::errc() || ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

}  // namespace trajopt::output
