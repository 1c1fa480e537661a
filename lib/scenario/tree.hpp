#pragma once
// Generic, format-independent scenario tree (internal to lib/scenario; no YAML/inih types).
// YAML and INI files both parse into Node; every node remembers where it was written so that
// validation errors can name FILE:LINE and the dotted key.
#include <string>
#include <string_view>
#include <vector>

namespace trajopt::scenario {

struct SourcePos {
  std::string file;  // path as given (or "--set KEY=VALUE" for command-line overrides)
  int line = 0;      // 1-based; 0 = no line
  std::string dir;   // directory against which relative paths (CSV tables) are resolved
};

struct MapEntry;

struct Node {
  enum class Kind { null, scalar, sequence, map };
  Kind kind = Kind::null;
  std::string text;           // scalar text
  bool quoted = false;        // YAML quoted scalar: a string, never a number/bool
  bool ini_value = false;     // INI scalar: may be split on commas where a list is expected
  std::vector<Node> items;    // sequence
  std::vector<MapEntry> entries;  // map, in file order
  SourcePos pos;              // where the value starts

  bool is_map() const { return kind == Kind::map; }
  bool is_seq() const { return kind == Kind::sequence; }
  bool is_scalar() const { return kind == Kind::scalar; }
  bool is_null() const { return kind == Kind::null; }
  const MapEntry* find(std::string_view key) const;
  MapEntry* find(std::string_view key);
};

struct MapEntry {
  std::string key;
  SourcePos key_pos;
  Node value;
};

std::string_view kind_name(const Node& n);  // "null", "a scalar", "a list", "a mapping"

// Parse one document (no include processing). `file` is used in positions and errors.
Node parse_yaml_text(std::string_view text, const std::string& file);
Node parse_ini_text(std::string_view text, const std::string& file);

// Read `path` (YAML, or INI when it ends in .ini), resolve `include:` recursively (paths
// relative to the including file; later includes win over earlier ones; the including file
// wins over all of them), return the merged tree without `include` keys.
Node load_tree(const std::string& path);

// Deep merge: maps merge key by key (recursively), anything else in `over` replaces `base`.
void merge_into(Node& base, const Node& over);

// Apply one "a.b.c=value" override (value parsed as a YAML scalar or flow collection).
// Sequence elements are addressed 1-based: vehicle.stages.2.thrust_n=2700. Missing map keys are
// created (validation later rejects unknown ones with a did-you-mean). `base_dir` resolves
// relative CSV paths given on the command line.
void apply_set(Node& root, const std::string& assignment, const std::string& base_dir);

// Levenshtein distance and the closest candidate (empty if nothing is reasonably close).
std::size_t edit_distance(std::string_view a, std::string_view b);
std::string closest(std::string_view word, const std::vector<std::string>& candidates);

}  // namespace trajopt::scenario
