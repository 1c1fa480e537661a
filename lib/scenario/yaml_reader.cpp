#include "scenario/yaml_reader.hpp"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/exceptions.h>
#include <yaml-cpp/mark.h>
#include <yaml-cpp/parser.h>

#include <algorithm>
#include <map>
#include <optional>
#include <sstream>

#include "scenario/error.hpp"
#include "scenario/limits.hpp"

namespace trajopt::scenario {

namespace {

std::size_t count_nodes(const Node& root) {
  std::size_t n = 0;
  std::vector<const Node*> stack{&root};
  while (!stack.empty()) {
    const Node* c = stack.back();
    stack.pop_back();
    ++n;
    for (const auto& i : c->items) stack.push_back(&i);
    for (const auto& e : c->entries) stack.push_back(&e.value);
  }
  return n;
}

// Builds Nodes from parser events; one open collection per frame.
class TreeBuilder final : public YAML::EventHandler {
 public:
  explicit TreeBuilder(const SourcePos& base) : base_(base) {}

  std::vector<Node> documents;
  std::size_t document_start = 0;  // byte offset of the last document's first token

  void OnDocumentStart(const YAML::Mark& mark) override {
    document_start = static_cast<std::size_t>(std::max(mark.pos, 0));
    anchors_.clear();  // anchors are per document
    root_.reset();
  }
  void OnDocumentEnd() override { documents.push_back(root_ ? std::move(*root_) : Node{}); }

  void OnNull(const YAML::Mark& mark, YAML::anchor_t anchor) override {
    key_must_be_scalar(mark);
    add(make(mark, Node::Kind::null), anchor);
  }
  void OnScalar(const YAML::Mark& mark, const std::string& tag, YAML::anchor_t anchor,
                const std::string& value) override {
    Node n = make(mark, Node::Kind::scalar);
    n.text = value;
    n.quoted = tag == "!" || tag == "tag:yaml.org,2002:str";
    add(std::move(n), anchor);
  }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t anchor) override {
    const auto it = anchors_.find(anchor);
    if (it == anchors_.end() || !it->second.node)
      fail(mark, "alias *" + name_of(anchor) + " is inside the node its anchor names (a recursive alias)");
    if (!it->second.node->is_scalar()) key_must_be_scalar(mark);  // an alias of a scalar may be a key
    if (nodes_ + it->second.size > limits::max_nodes) too_many(mark);
    nodes_ += it->second.size;
    Node copy = *it->second.node;
    copy.pos.line = line(mark);
    add(std::move(copy), 0, false);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                       YAML::EmitterStyle::value) override {
    open(mark, Node::Kind::sequence, anchor);
  }
  void OnSequenceEnd() override { close(); }
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                  YAML::EmitterStyle::value) override {
    open(mark, Node::Kind::map, anchor);
  }
  void OnMapEnd() override { close(); }
  void OnAnchor(const YAML::Mark&, const std::string& name) override { pending_anchor_ = name; }

  int line(const YAML::Mark& mark) const { return mark.line >= 0 ? mark.line + 1 : base_.line; }

  [[noreturn]] void fail(const YAML::Mark& mark, const std::string& msg) const { fail_at(line(mark), msg); }
  [[noreturn]] void fail_at(int ln, const std::string& msg) const { throw ScenarioError(base_.file, ln, "", msg); }

 private:
  struct Frame {
    Node node;
    std::string path;
    YAML::anchor_t anchor = 0;
    bool have_key = false;
    std::string key;
    SourcePos key_pos;
  };
  struct Anchored {
    std::optional<Node> node;  // empty while the anchored node is still open
    std::size_t size = 0;
  };

  Node make(const YAML::Mark& mark, Node::Kind kind) {
    if (++nodes_ > limits::max_nodes) too_many(mark);
    Node n;
    n.kind = kind;
    n.pos = base_;
    n.pos.line = line(mark);
    return n;
  }

  [[noreturn]] void too_many(const YAML::Mark& mark) const { too_many(line(mark)); }
  [[noreturn]] void too_many(int ln) const {
    fail_at(ln, "more than " + std::to_string(limits::max_nodes) +
                   " values (after expanding aliases); put large tables in a CSV file");
  }

  std::string name_of(YAML::anchor_t a) const {
    const auto it = names_.find(a);
    return it == names_.end() ? std::to_string(a) : it->second;
  }

  // A mapping key must be a scalar: reject a collection, null or alias in key position.
  void key_must_be_scalar(const YAML::Mark& mark) const {
    if (!stack_.empty() && stack_.back().node.is_map() && !stack_.back().have_key)
      fail(mark, "mapping keys must be plain names");
  }

  void remember(YAML::anchor_t anchor) {
    if (anchor == 0) return;
    names_[anchor] = pending_anchor_;
    anchors_[anchor] = Anchored{};
  }

  std::string child_path() const {
    if (stack_.empty()) return {};
    const Frame& f = stack_.back();
    const std::string last = f.node.is_map() ? f.key : std::to_string(f.node.items.size() + 1);
    return f.path.empty() ? last : f.path + "." + last;
  }

  void open(const YAML::Mark& mark, Node::Kind kind, YAML::anchor_t anchor) {
    key_must_be_scalar(mark);
    if (stack_.size() >= limits::max_depth)
      fail(mark, "nested more than " + std::to_string(limits::max_depth) + " levels deep");
    remember(anchor);
    Frame f;
    f.path = child_path();
    f.anchor = anchor;
    f.node = make(mark, kind);
    stack_.push_back(std::move(f));
  }

  void close() {
    Frame f = std::move(stack_.back());
    stack_.pop_back();
    add(std::move(f.node), f.anchor, false);
  }

  void add(Node n, YAML::anchor_t anchor, bool fresh = true) {
    if (fresh) remember(anchor);
    if (anchor != 0) {
      const std::size_t size = count_nodes(n);
      if (nodes_ + size > limits::max_nodes) too_many(n.pos.line);
      nodes_ += size;  // the stored copy
      anchors_[anchor] = Anchored{n, size};
    }
    if (stack_.empty()) {
      root_ = std::move(n);
      return;
    }
    Frame& f = stack_.back();
    if (f.node.is_seq()) {
      f.node.items.push_back(std::move(n));
      return;
    }
    if (!f.have_key) {
      const std::string full = f.path.empty() ? n.text : f.path + "." + n.text;
      if (const MapEntry* prev = f.node.find(n.text))
        throw ScenarioError(base_.file, n.pos.line, full,
                            "duplicate key (first defined at line " + std::to_string(prev->key_pos.line) + ")");
      f.key = std::move(n.text);
      f.key_pos = n.pos;
      f.have_key = true;
      return;
    }
    f.node.entries.push_back(MapEntry{std::move(f.key), f.key_pos, std::move(n)});
    f.have_key = false;
  }

  SourcePos base_;
  std::vector<Frame> stack_;
  std::optional<Node> root_;
  std::map<YAML::anchor_t, Anchored> anchors_;
  std::map<YAML::anchor_t, std::string> names_;
  std::string pending_anchor_;
  std::size_t nodes_ = 0;
};

std::string describe(char c) {
  if (c == '\n' || c == '\r') return "end of line";
  return std::string("'") + c + "'";
}

}  // namespace

std::vector<Node> parse_yaml_documents(std::string_view text, const SourcePos& base) {
  std::istringstream in{std::string(text)};
  TreeBuilder b(base);
  try {
    YAML::Parser parser(in);
    std::optional<std::size_t> previous;
    while (parser.HandleNextDocument(b)) {
      // Every document consumes at least one token, except when yaml-cpp meets a token it cannot
      // place at the top level: it then returns the same empty document forever.
      if (previous && *previous == b.document_start) {
        const char c = b.document_start < text.size() ? text[b.document_start] : '\n';
        const auto line = 1 + std::count(text.begin(), text.begin() + static_cast<long>(std::min(b.document_start, text.size())), '\n');
        throw ScenarioError(base.file, static_cast<int>(line), "",
                            "YAML syntax error: unexpected " + describe(c) + " (expected a key or a value)");
      }
      previous = b.document_start;
    }
  } catch (const YAML::Exception& e) {
    int line = e.mark.line >= 0 ? e.mark.line + 1 : 1;
    // yaml-cpp reports truncation one past the last line; point at the last line instead.
    const int lines = static_cast<int>(std::count(text.begin(), text.end(), '\n')) +
                      (text.empty() || text.back() == '\n' ? 0 : 1);
    std::string where;
    if (line > lines) { line = std::max(lines, 1); where = " (at end of file: truncated?)"; }
    throw ScenarioError(base.file, line, "", "YAML syntax error: " + e.msg + where);
  }
  return std::move(b.documents);
}

}  // namespace trajopt::scenario
