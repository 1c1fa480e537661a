#include "sweep/records.hpp"

#include <fmt/format.h>

#include <cstring>
#include <fstream>
#include <sstream>

#include "output/atomic_file.hpp"
#include "output/csv.hpp"

namespace trajopt::sweep {

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) return {};
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string value_of(const std::vector<std::pair<std::string, std::string>>& kv, const std::string& key) {
  for (const auto& [k, v] : kv)
    if (k == key) return v;
  return {};
}

// The last non-empty line of a log: the error message of a case that exited 2.
std::string last_line(const fs::path& log) {
  std::istringstream in(slurp(log));
  std::string line, last;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (!line.empty()) last = line;
  }
  return last;
}

constexpr const char* plan_csv = "plan.csv";
constexpr const char* info_csv = "sweep_info.csv";

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ";") + x;
  return s;
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  if (s.empty()) return out;
  std::stringstream in(s);
  std::string part;
  while (std::getline(in, part, ';')) out.push_back(part);
  return out;
}

}  // namespace

std::vector<std::pair<std::string, std::string>> read_summary(const fs::path& case_dir) {
  std::vector<std::pair<std::string, std::string>> kv;
  const std::string text = slurp(case_dir / "summary.csv");
  if (text.empty()) return kv;
  try {
    const auto doc = output::parse_csv(text);
    if (doc.header.size() != 2) return kv;
    for (const auto& row : doc.rows) kv.emplace_back(row[0], row[1]);
  } catch (const std::exception&) {
    kv.clear();
  }
  return kv;
}

bool is_complete(const CaseRecord& r, const std::string& hash, const fs::path& case_dir) {
  std::error_code ec;
  return r.hash == hash && (r.exit_code == 0 || r.exit_code == 1) && fs::is_regular_file(case_dir / "summary.csv", ec);
}

CaseRecord record_of(const Case& c, const ProcessEnd& end, double timeout_s, const fs::path& case_dir, const fs::path& log) {
  CaseRecord r;
  r.index = c.index;
  r.hash = c.hash;
  r.wall_s = end.wall_s;
  r.exit_code = end.signal ? 128 + end.signal : end.exit_code;
  const auto summary = read_summary(case_dir);
  const std::string status = value_of(summary, "status");
  const bool finished = !end.signal && (end.exit_code == 0 || end.exit_code == 1);
  if (finished && !status.empty()) {  // a result (even if a stop request came too late to matter)
    r.status = status;
    if (end.exit_code == 1) {
      r.reason = value_of(summary, "failure");
      if (r.reason.empty()) r.reason = value_of(summary, "evaluation_failure");
      if (r.reason.empty()) r.reason = "exit 1: " + r.status;
    }
  } else if (end.timed_out) {
    r.status = "timeout";
    r.reason = fmt::format("stopped after sweep.case_timeout_s = {} s", timeout_s);
  } else if (end.stopped || end.exit_code == 130) {
    r.status = "interrupted";
    r.reason = "the sweep was interrupted";
  } else if (end.signal) {
    r.status = "crashed";
    r.reason = fmt::format("killed by signal {} ({})", end.signal, strsignal(end.signal));
  } else if (finished) {
    r.status = "error";
    r.reason = fmt::format("exit {} without a summary.csv", end.exit_code);
  } else if (end.exit_code == 2) {
    r.status = "invalid";
    r.reason = last_line(log);
  } else {
    r.status = "error";
    r.reason = fmt::format("exit {}: {}", end.exit_code, last_line(log));
  }
  return r;
}

void write_record(const fs::path& case_dir, const CaseRecord& r) {
  output::KeyValueTable kv;
  kv.set("case", static_cast<long long>(r.index)).set("scenario_hash", r.hash).set("exit_code", r.exit_code);
  kv.set("status", r.status).set("reason", r.reason).set("wall_s", r.wall_s);
  output::write_file_atomically(case_dir / record_file, kv.text());
}

std::optional<CaseRecord> read_record(const fs::path& case_dir) {
  const std::string text = slurp(case_dir / record_file);
  if (text.empty()) return std::nullopt;
  try {
    CaseRecord r;
    const auto doc = output::parse_csv(text);
    std::vector<std::pair<std::string, std::string>> kv;
    for (const auto& row : doc.rows) kv.emplace_back(row[0], row[1]);
    r.index = std::stoull(value_of(kv, "case"));
    r.hash = value_of(kv, "scenario_hash");
    r.exit_code = std::stoi(value_of(kv, "exit_code"));
    r.status = value_of(kv, "status");
    r.reason = value_of(kv, "reason");
    r.wall_s = std::stod(value_of(kv, "wall_s"));
    return r;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

void remove_record(const fs::path& case_dir) {
  std::error_code ec;
  fs::remove(case_dir / record_file, ec);
}

PlanFile plan_file(const Plan& plan) {
  PlanFile p;
  p.name = plan.spec.name;
  p.command = to_string(plan.spec.command);
  for (const auto& a : plan.spec.axes) p.axis_keys.push_back(a.key);
  p.summary_keys = plan.spec.summary_keys;
  for (const auto& c : plan.cases) p.rows.push_back({c.index, c.dir, c.hash, c.values});
  return p;
}

void write_plan_files(const fs::path& dir, const PlanFile& p) {
  output::KeyValueTable info;
  info.set("name", p.name).set("command", p.command).set("cases", static_cast<long long>(p.rows.size()));
  info.set("axes", join(p.axis_keys)).set("summary_keys", join(p.summary_keys));
  std::vector<std::string> header{"case", "dir", "hash"};
  header.insert(header.end(), p.axis_keys.begin(), p.axis_keys.end());
  output::CsvTable t(header);
  for (const auto& r : p.rows) {
    t.add(static_cast<long long>(r.index)).add(r.dir).add(r.hash);
    for (const auto& v : r.values) t.add(v);
    t.end_row();
  }
  output::write_files_atomically(dir, {{plan_csv, t.text()}, {info_csv, info.text()}});
}

PlanFile read_plan_files(const fs::path& dir) {
  PlanFile p;
  const fs::path info_path = dir / info_csv, plan_path = dir / plan_csv;
  const std::string info_text = slurp(info_path), plan_text = slurp(plan_path);
  if (info_text.empty() || plan_text.empty())
    throw std::runtime_error(fmt::format("{}: no sweep here (missing {} or {})", dir.string(), info_csv, plan_csv));
  output::CsvDocument info, plan;
  try {
    info = output::parse_csv(info_text);
  } catch (const std::exception& e) {
    throw std::runtime_error(fmt::format("{}:{}", info_path.string(), e.what()));
  }
  try {
    plan = output::parse_csv(plan_text);
  } catch (const std::exception& e) {
    throw std::runtime_error(fmt::format("{}:{}", plan_path.string(), e.what()));
  }
  std::vector<std::pair<std::string, std::string>> kv;
  for (const auto& row : info.rows)
    if (row.size() == 2) kv.emplace_back(row[0], row[1]);
  p.name = value_of(kv, "name");
  p.command = value_of(kv, "command");
  p.axis_keys = split(value_of(kv, "axes"));
  p.summary_keys = split(value_of(kv, "summary_keys"));
  if (plan.header.size() != 3 + p.axis_keys.size())
    throw std::runtime_error(fmt::format("{}:1: {} columns, expected case, dir, hash and {} axes", plan_path.string(),
                                         plan.header.size(), p.axis_keys.size()));
  for (std::size_t i = 0; i < plan.rows.size(); ++i) {
    const auto& row = plan.rows[i];
    PlanFile::Row r;
    if (row[0] != std::to_string(i) || row[1].empty() || row[1].find('/') != std::string::npos || row[2].size() != 16)
      throw std::runtime_error(fmt::format("{}:{}: malformed row", plan_path.string(), i + 2));
    r.index = i;
    r.dir = row[1];
    r.hash = row[2];
    r.values.assign(row.begin() + 3, row.end());
    p.rows.push_back(std::move(r));
  }
  return p;
}

Merged merge_cases(const fs::path& dir, const PlanFile& p) {
  std::vector<std::string> header{"case", "dir"};
  header.insert(header.end(), p.axis_keys.begin(), p.axis_keys.end());
  for (const char* h : {"status", "exit_code", "reason"}) header.push_back(h);
  header.insert(header.end(), p.summary_keys.begin(), p.summary_keys.end());
  output::CsvTable t(header);
  Merged m;
  for (const auto& row : p.rows) {
    const fs::path case_dir = dir / "cases" / row.dir;
    t.add(static_cast<long long>(row.index)).add(row.dir);
    for (const auto& v : row.values) t.add(v);
    const auto rec = read_record(case_dir);
    const bool ours = rec && rec->hash == row.hash && rec->index == row.index;
    std::vector<std::pair<std::string, std::string>> summary;
    if (!rec) {
      t.add("not_run").add("").add("");
      ++m.not_run;
    } else if (!ours) {
      t.add("stale").add("").add("the folder holds the result of another scenario: run the sweep again");
      ++m.not_run;
    } else {
      t.add(rec->status).add(rec->exit_code).add(rec->reason);
      if (rec->exit_code == 0) ++m.ok;
      else ++m.failed;
      if (is_complete(*rec, row.hash, case_dir)) summary = read_summary(case_dir);
    }
    for (const auto& k : p.summary_keys) t.add(value_of(summary, k));
    t.end_row();
  }
  m.csv = t.text();
  return m;
}

}  // namespace trajopt::sweep
