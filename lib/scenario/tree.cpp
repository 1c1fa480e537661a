#include "scenario/tree.hpp"

#include <ini.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "core/text.hpp"
#include "scenario/error.hpp"
#include "scenario/limits.hpp"
#include "scenario/text_file.hpp"
#include "scenario/yaml_reader.hpp"

namespace trajopt::scenario {

namespace fs = std::filesystem;

const MapEntry* Node::find(std::string_view key) const {
  for (const auto& e : entries)
    if (e.key == key) return &e;
  return nullptr;
}

MapEntry* Node::find(std::string_view key) {
  for (auto& e : entries)
    if (e.key == key) return &e;
  return nullptr;
}

std::string_view kind_name(const Node& n) {
  switch (n.kind) {
    case Node::Kind::null: return "an empty value";
    case Node::Kind::scalar: return "a scalar";
    case Node::Kind::sequence: return "a list";
    case Node::Kind::map: return "a mapping";
  }
  return "?";
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string closest(std::string_view word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = static_cast<std::size_t>(-1);
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(word, c);
    if (d < best_d) { best_d = d; best = c; }
  }
  // "Reasonably close": at most 3 edits and fewer than half the characters of the word.
  const std::size_t limit = std::min<std::size_t>(3, std::max<std::size_t>(1, word.size() / 2));
  return best_d <= limit ? best : std::string{};
}

namespace {

std::string dir_of(const std::string& file) {
  fs::path p = fs::path(file).parent_path();
  return p.empty() ? std::string(".") : p.string();
}

// Rejects NUL/control bytes and invalid UTF-8 (binary garbage) before any parser sees it.
void check_text(std::string_view text, const std::string& file) {
  int line = 1;
  for (std::size_t i = 0; i < text.size();) {
    const auto c = static_cast<unsigned char>(text[i]);
    auto bad = [&](const char* what) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "0x%02x", c);
      throw ScenarioError(file, line, "", std::string("not a text file: ") + what + " (byte " +
                                              hex + ")");
    };
    if (c == '\n') { ++line; ++i; continue; }
    if (c < 0x80) {
      if (c < 0x20 && c != '\t' && c != '\r') bad("control character");
      if (c == 0x7f) bad("control character");
      ++i;
      continue;
    }
    int len = (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xe ? 3 : (c >> 3) == 0x1e ? 4 : 0;
    if (len == 0 || i + len > text.size()) bad("invalid UTF-8");
    for (int k = 1; k < len; ++k)
      if ((static_cast<unsigned char>(text[i + k]) >> 6) != 0x2) bad("invalid UTF-8");
    i += len;
  }
}

bool only_blank_or_comments(std::string_view text) {
  std::istringstream in{std::string(text)};
  std::string l;
  while (std::getline(in, l)) {
    auto p = l.find_first_not_of(" \t\r");
    if (p == std::string::npos) continue;
    if (l[p] == '#' || l[p] == ';') continue;
    if (l.compare(p, 3, "---") == 0 && l.find_first_not_of(" \t\r-", p) == std::string::npos)
      continue;
    return false;
  }
  return true;
}

// One YAML value written inline (an INI flow collection, a --set value): at most one document.
Node yaml_value(const std::string& text, const SourcePos& pos, const std::string& key) {
  std::vector<Node> docs;
  try {
    docs = parse_yaml_documents(text, pos);
  } catch (const ScenarioError& e) {
    throw ScenarioError(pos.file, pos.line, key, "cannot parse value '" + text + "': " + e.message());
  }
  if (docs.size() > 1)
    throw ScenarioError(pos.file, pos.line, key, "cannot parse value '" + text + "': more than one YAML document");
  Node n = docs.empty() ? Node{} : std::move(docs[0]);
  n.pos = pos;
  return n;
}

}  // namespace

Node parse_yaml_text(std::string_view text, const std::string& file) {
  check_text(text, file);
  if (only_blank_or_comments(text))
    throw ScenarioError(file, 0, "", "file is empty (expected a mapping of scenario keys)");
  auto docs = parse_yaml_documents(text, SourcePos{file, 1, dir_of(file)});
  if (docs.size() != 1)
    throw ScenarioError(file, 0, "",
                        "expected exactly one YAML document, found " + std::to_string(docs.size()));
  Node root = std::move(docs[0]);
  if (!root.is_map())
    throw ScenarioError(file, root.pos.line, "",
                        "the top level must be a mapping of keys, found " +
                            std::string(kind_name(root)));
  root.pos.line = 1;
  return root;
}

// ---------------------------------------------------------------------------------- INI ----

namespace {

std::vector<std::string> split(std::string_view s, char sep) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const auto p = s.find(sep, start);
    out.push_back(trim(s.substr(start, p == std::string_view::npos ? s.npos : p - start)));
    if (p == std::string_view::npos) break;
    start = p + 1;
  }
  return out;
}

struct IniState {
  std::string file;
  std::string dir;
  std::vector<std::string> lines;
  std::size_t cursor = 0;  // next line index to search from
  std::string section;
  bool first = true;
  int section_line = 0;
  Node root;
  std::map<std::string, int> seen;  // "section\nkey" -> line (duplicate detection)
  std::string error;                // exception text captured inside the C callback
  bool failed = false;
  ScenarioError pending{"", 0, "", ""};
};

// inih gives no line numbers (Debian builds it without INI_HANDLER_LINENO): follow the
// callbacks through the text, which inih reports strictly in file order.
int find_section_line(IniState& st, const std::string& section) {
  for (std::size_t i = st.cursor; i < st.lines.size(); ++i) {
    const std::string t = trim(st.lines[i]);
    if (t.size() >= 2 && t.front() == '[') {
      const auto close = t.find(']');
      if (close != std::string::npos && trim(t.substr(1, close - 1)) == section) {
        st.cursor = i + 1;
        return static_cast<int>(i + 1);
      }
    }
  }
  return 0;
}

int find_key_line(IniState& st, const std::string& name) {
  for (std::size_t i = st.cursor; i < st.lines.size(); ++i) {
    const std::string t = trim(st.lines[i]);
    if (t.compare(0, name.size(), name) == 0) {
      const std::string rest = trim(t.substr(name.size()));
      if (!rest.empty() && (rest[0] == '=' || rest[0] == ':')) {
        st.cursor = i + 1;
        return static_cast<int>(i + 1);
      }
    }
  }
  return 0;
}

Node ini_value(const std::string& raw, const SourcePos& pos, const std::string& key) {
  Node n;
  n.pos = pos;
  const std::string v = trim(raw);
  if (v.empty()) return n;  // null
  if (v.front() == '[' || v.front() == '{') {
    // Flow collections (e.g. tables [[0.5, 0.2], [1.0, 0.4]]) use YAML flow syntax.
    Node out = yaml_value(v, pos, key);
    // all sub-nodes sit on the INI line
    std::vector<Node*> stack{&out};
    while (!stack.empty()) {
      Node* c = stack.back();
      stack.pop_back();
      c->pos = pos;
      for (auto& i : c->items) stack.push_back(&i);
      for (auto& e : c->entries) { e.key_pos = pos; stack.push_back(&e.value); }
    }
    return out;
  }
  n.kind = Node::Kind::scalar;
  if (v.size() >= 2 && v.front() == '"' && v.back() == '"') {
    n.text = v.substr(1, v.size() - 2);
    n.quoted = true;
  } else {
    n.text = v;
    n.ini_value = true;
  }
  return n;
}

Node* ensure_map_child(Node& parent, const std::string& key, const SourcePos& pos) {
  if (MapEntry* e = parent.find(key)) {
    if (!e->value.is_map())
      throw ScenarioError(pos.file, pos.line, key,
                          "'" + key + "' is already a value (line " +
                              std::to_string(e->key_pos.line) + "), cannot hold sub-keys");
    return &e->value;
  }
  Node child;
  child.kind = Node::Kind::map;
  child.pos = pos;
  parent.entries.push_back(MapEntry{key, pos, std::move(child)});
  return &parent.entries.back().value;
}

int ini_handler(void* user, const char* section, const char* name, const char* value) {
  auto& st = *static_cast<IniState*>(user);
  try {
    const std::string raw = section ? section : "";
    std::string sec = raw;
    // The alias [vehicle.stage.N] of the stage arrays is accepted; the tree key is `stages`.
    if (sec.rfind("vehicle.stage.", 0) == 0 && sec.size() > 14 &&
        sec.find_first_not_of("0123456789", 14) == std::string::npos)
      sec = "vehicle.stages." + sec.substr(14);
    if (st.first || sec != st.section) {
      st.section = sec;
      st.first = false;
      st.section_line = sec.empty() ? 0 : find_section_line(st, raw);
    }
    if (!name) return 1;
    const std::string nm = name;
    const int line = find_key_line(st, nm);
    SourcePos pos{st.file, line, st.dir};
    const std::string full = sec.empty() ? nm : sec + "." + nm;
    if (auto it = st.seen.find(full); it != st.seen.end())
      throw ScenarioError(st.file, line, full,
                          "duplicate key (first defined at line " + std::to_string(it->second) +
                              ")");
    st.seen[full] = line;
    const auto sec_parts = sec.empty() ? std::vector<std::string>{} : split(sec, '.');
    const auto parts = split(nm, '.');
    if (sec_parts.size() + parts.size() > limits::max_depth)
      throw ScenarioError(st.file, line, "",
                          "key '" + (full.size() > 80 ? full.substr(0, 80) + "…" : full) + "' has " +
                              std::to_string(sec_parts.size() + parts.size()) + " components, more than " +
                              std::to_string(limits::max_depth) + " levels of nesting");
    Node* cur = &st.root;
    std::string path;
    if (!sec.empty()) {
      SourcePos spos{st.file, st.section_line, st.dir};
      for (const auto& part : sec_parts) {
        if (part.empty())
          throw ScenarioError(st.file, st.section_line, sec, "empty component in section name");
        path += path.empty() ? part : "." + part;
        cur = ensure_map_child(*cur, part, spos);
      }
    }
    for (std::size_t i = 0; i + 1 < parts.size(); ++i) cur = ensure_map_child(*cur, parts[i], pos);
    const std::string& leaf = parts.back();
    if (MapEntry* e = cur->find(leaf))
      throw ScenarioError(st.file, line, full,
                          "duplicate key (first defined at line " +
                              std::to_string(e->key_pos.line) + ")");
    cur->entries.push_back(MapEntry{leaf, pos, ini_value(value ? value : "", pos, full)});
    return 1;
  } catch (const ScenarioError& e) {
    st.pending = e;
    st.failed = true;
    return 0;
  }
}

// [vehicle.stages.1], [vehicle.stages.2] → a list. A map whose keys are all positive integers
// becomes a sequence; the indices must be exactly 1..N.
void ini_maps_to_lists(Node& n, const std::string& path) {
  for (auto& e : n.entries)
    ini_maps_to_lists(e.value, path.empty() ? e.key : path + "." + e.key);
  if (!n.is_map() || n.entries.empty()) return;
  std::vector<std::pair<long, MapEntry*>> idx;
  for (auto& e : n.entries) {
    if (e.key.empty() || e.key.find_first_not_of("0123456789") != std::string::npos) return;
    if (e.key.size() > 6)
      throw ScenarioError(e.key_pos.file, e.key_pos.line, path + "." + e.key,
                          "list index " + e.key + " is too large");
    idx.emplace_back(std::stol(e.key), &e);
  }
  std::sort(idx.begin(), idx.end(), [](auto& a, auto& b) { return a.first < b.first; });
  Node seq;
  seq.kind = Node::Kind::sequence;
  seq.pos = n.pos;
  for (std::size_t i = 0; i < idx.size(); ++i) {
    if (idx[i].first != static_cast<long>(i + 1))
      throw ScenarioError(idx[i].second->key_pos.file, idx[i].second->key_pos.line,
                          path + "." + idx[i].second->key,
                          "list sections must be numbered 1.." + std::to_string(idx.size()) +
                              " without gaps");
    seq.items.push_back(std::move(idx[i].second->value));
  }
  n = std::move(seq);
}

}  // namespace

Node parse_ini_text(std::string_view text, const std::string& file) {
  check_text(text, file);
  if (only_blank_or_comments(text))
    throw ScenarioError(file, 0, "", "file is empty (expected scenario keys)");
  IniState st;
  st.file = file;
  st.dir = dir_of(file);
  {
    std::istringstream in{std::string(text)};
    std::string l;
    while (std::getline(in, l)) {
      st.lines.push_back(l);
      if (l.size() > limits::max_line_bytes)
        throw ScenarioError(file, static_cast<int>(st.lines.size()), "",
                            "line is longer than " + std::to_string(limits::max_line_bytes >> 20) + " MiB");
    }
  }
  st.root.kind = Node::Kind::map;
  st.root.pos = SourcePos{file, 1, st.dir};
  // Debian's inih exposes its compile-time options as globals: unlimited line length,
  // no multi-line continuation (an indented line is an error, not a silent append),
  // stop at the first error so the reported line is the first bad one.
  ini_use_stack = false;
  ini_allow_realloc = true;
  ini_max_line = static_cast<int>(limits::max_line_bytes) + 16;  // room for the line end: no line is split
  ini_allow_multiline = false;
  ini_stop_on_first_error = true;
  const std::string buf(text);
  const int rc = ini_parse_string(buf.c_str(), ini_handler, &st);
  if (st.failed) throw st.pending;
  if (rc > 0) {
    const auto i = static_cast<std::size_t>(rc - 1);
    throw ScenarioError(file, rc, "",
                        "INI syntax error (expected '[section]' or 'key = value')" +
                            (i < st.lines.size() ? ": '" + trim(st.lines[i]) + "'" : std::string{}));
  }
  if (rc < 0) throw ScenarioError(file, 0, "", "INI parser failed (out of memory)");
  ini_maps_to_lists(st.root, "");
  return st.root;
}

// ------------------------------------------------------------------------- merge / include --

void merge_into(Node& base, const Node& over) {
  if (base.is_map() && over.is_map()) {
    for (const auto& e : over.entries) {
      if (MapEntry* b = base.find(e.key)) {
        b->key_pos = e.key_pos;
        merge_into(b->value, e.value);
      } else {
        base.entries.push_back(e);
      }
    }
    base.pos = over.pos;
    return;
  }
  base = over;
}

namespace {

std::string read_file(const std::string& path, const SourcePos* from, const std::string& key) {
  try {
    return read_text_file(path);
  } catch (const FileReadError& e) {
    if (from)
      throw ScenarioError(from->file, from->line, key,
                          e.unopenable() ? "cannot open included file '" + path + "'"
                                         : "'" + path + "' " + e.what());
    throw ScenarioError(path == "-" ? stdin_name : path, 0, "",
                        e.unopenable() ? std::string("cannot open file") : std::string(e.what()));
  }
}

bool is_ini(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".ini";
}

Node load_recursive(const std::string& path, std::vector<std::string>& stack, std::size_t& loads,
                    const SourcePos* from) {
  const bool from_stdin = !from && path == "-";
  // Includes may share files (a diamond): bound the loads, not only the cycles.
  if (from && ++loads > limits::max_includes)
    throw ScenarioError(from->file, from->line, "include",
                        "more than " + std::to_string(limits::max_includes) + " included files in one scenario");
  std::error_code ec;
  const std::string canon = from_stdin ? std::string(stdin_name) : fs::weakly_canonical(path, ec).string();
  for (std::size_t i = 0; i < stack.size(); ++i) {
    if (stack[i] == canon) {
      std::string chain;
      for (std::size_t k = i; k < stack.size(); ++k) chain += stack[k] + " -> ";
      chain += canon;
      throw ScenarioError(from->file, from->line, "include", "include cycle: " + chain);
    }
  }
  const std::string text = read_file(path, from, "include");
  // Standard input is YAML, its relative paths relative to the current directory.
  Node self = from_stdin     ? parse_yaml_text(text, stdin_name)
              : is_ini(path) ? parse_ini_text(text, path)
                             : parse_yaml_text(text, path);

  auto it = std::find_if(self.entries.begin(), self.entries.end(),
                         [](const MapEntry& e) { return e.key == "include"; });
  if (it == self.entries.end()) return self;
  MapEntry inc = std::move(*it);
  self.entries.erase(it);

  std::vector<Node> list;
  if (inc.value.is_scalar() && inc.value.ini_value) {
    for (const auto& part : split(inc.value.text, ',')) {
      Node s = inc.value;
      s.text = part;
      list.push_back(s);
    }
  } else if (inc.value.is_scalar()) {
    list.push_back(inc.value);
  } else if (inc.value.is_seq()) {
    list = inc.value.items;
  } else {
    throw ScenarioError(inc.key_pos.file, inc.key_pos.line, "include",
                        "expected a file path or a list of paths, found " +
                            std::string(kind_name(inc.value)));
  }
  Node merged;
  merged.kind = Node::Kind::map;
  stack.push_back(canon);
  for (const Node& item : list) {
    if (!item.is_scalar() || item.text.empty())
      throw ScenarioError(item.pos.file, item.pos.line, "include",
                          "expected a file path, found " + std::string(kind_name(item)));
    fs::path p(item.text);
    if (p.is_relative()) p = fs::path(dir_of(path)) / p;
    const Node sub = load_recursive(p.lexically_normal().string(), stack, loads, &item.pos);
    merge_into(merged, sub);
  }
  stack.pop_back();
  merge_into(merged, self);
  merged.pos = self.pos;
  return merged;
}

}  // namespace

Node load_tree(const std::string& path) {
  std::vector<std::string> stack;
  std::size_t loads = 0;
  return load_recursive(path, stack, loads, nullptr);
}

// ---------------------------------------------------------------------------------- --set --

void apply_set(Node& root, const std::string& assignment, const std::string& base_dir) {
  const std::string origin = "--set " + assignment;
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ScenarioError(origin, 0, "", "expected KEY=VALUE");
  const std::string key = trim(assignment.substr(0, eq));
  const std::string value = assignment.substr(eq + 1);
  SourcePos pos{origin, 0, base_dir};
  const auto parts = split(key, '.');
  for (const auto& p : parts)
    if (p.empty()) throw ScenarioError(origin, 0, key, "empty component in key path");
  if (parts[0] == "include")
    throw ScenarioError(origin, 0, key, "includes cannot be changed with --set");

  Node val = yaml_value(value, pos, key);
  std::vector<Node*> stack{&val};
  while (!stack.empty()) {
    Node* c = stack.back();
    stack.pop_back();
    c->pos = pos;
    for (auto& i : c->items) stack.push_back(&i);
    for (auto& e : c->entries) { e.key_pos = pos; stack.push_back(&e.value); }
  }

  Node* cur = &root;
  std::string path;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const std::string& part = parts[i];
    const bool last = i + 1 == parts.size();
    const std::string here = path.empty() ? part : path + "." + part;
    if (cur->is_seq()) {
      if (part.find_first_not_of("0123456789") != std::string::npos)
        throw ScenarioError(origin, 0, here,
                            "'" + path + "' is a list: address its elements as " + path +
                                ".1 … " + path + "." + std::to_string(cur->items.size()));
      const unsigned long k = part.size() > 6 ? 0 : std::stoul(part);
      if (k < 1 || k > cur->items.size())
        throw ScenarioError(origin, 0, here,
                            "index " + part + " out of range (the list has " +
                                std::to_string(cur->items.size()) + " elements, numbered from 1)");
      Node& child = cur->items[k - 1];
      if (last) { child = val; return; }
      cur = &child;
    } else {
      if (cur->is_null()) { cur->kind = Node::Kind::map; cur->pos = pos; }
      if (!cur->is_map())
        throw ScenarioError(origin, 0, here,
                            "'" + path + "' is a single value, it has no sub-key '" + part + "'");
      MapEntry* e = cur->find(part);
      if (!e) {
        Node child;
        child.kind = last ? Node::Kind::null : Node::Kind::map;
        child.pos = pos;
        cur->entries.push_back(MapEntry{part, pos, std::move(child)});
        e = &cur->entries.back();
      }
      e->key_pos = pos;
      if (last) { e->value = val; return; }
      cur = &e->value;
    }
    path = here;
  }
}

}  // namespace trajopt::scenario
