// ConfigNode: parsing YAML into a tree that remembers where every value came from, and emitting it
// back.
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unordered_map>

#include <yaml-cpp/anchor.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include "skillab/config.hpp"

namespace skillab {

std::string SourceLoc::describe() const {
  if (!override.empty()) return "override `" + override + "`";
  if (file.empty()) return "<built-in>";
  if (line <= 0) return file;
  return file + ":" + std::to_string(line) + ":" + std::to_string(column);
}

ConfigError::ConfigError(const SourceLoc& where, const std::string& message)
    : std::runtime_error(where.describe() + ": " + message), where_(where) {}

ConfigNode ConfigNode::scalar(std::string value, SourceLoc loc, bool quoted) {
  ConfigNode n;
  n.type_ = Type::Scalar;
  n.scalar_ = std::move(value);
  n.quoted_ = quoted;
  n.loc_ = std::move(loc);
  return n;
}
ConfigNode ConfigNode::map(SourceLoc loc) {
  ConfigNode n;
  n.type_ = Type::Map;
  n.loc_ = std::move(loc);
  return n;
}
ConfigNode ConfigNode::sequence(SourceLoc loc) {
  ConfigNode n;
  n.type_ = Type::Sequence;
  n.loc_ = std::move(loc);
  return n;
}

namespace {

SourceLoc loc_of(const YAML::Mark& m, const std::string& file, const std::string& override_text) {
  SourceLoc l;
  if (!override_text.empty()) {
    l.override = override_text;
    return l;
  }
  l.file = file;
  if (m.line >= 0) {
    l.line = m.line + 1;
    l.column = m.column + 1;
  }
  return l;
}

// Builds a ConfigNode tree straight from the parser's events, so the limits (depth, aliases,
// expanded nodes) are checked as the text is read: an alias is copied only once its size is known
// to fit, and keys are checked for duplicates with a hash set per open map.
class TreeBuilder final : public YAML::EventHandler {
 public:
  TreeBuilder(const std::string& file, const std::string& ov, const YamlLimits& limits)
      : file_(file), ov_(ov), limits_(limits) {}

  ConfigNode take() { return std::move(root_); }

  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}

  void OnNull(const YAML::Mark& mark, YAML::anchor_t anchor) override {
    ConfigNode n;
    n.set_loc(loc(mark));
    finish(std::move(n), anchor, 1, 0);
  }

  void OnAlias(const YAML::Mark& mark, YAML::anchor_t anchor) override {
    const auto it = anchors_.find(anchor);
    if (it == anchors_.end())
      throw ConfigError(loc(mark),
                        "an alias refers to a node that contains it (a recursive alias)");
    if (++aliases_ > limits_.max_aliases)
      throw ConfigError(loc(mark), "more than " + std::to_string(limits_.max_aliases) +
                                       " aliases (*name) in one YAML text (the limit)");
    const Anchored& a = it->second;
    if (nodes_ + a.nodes > limits_.max_nodes)
      throw ConfigError(loc(mark), "the YAML expands to more than " +
                                       std::to_string(limits_.max_nodes) +
                                       " nodes (the limit; an alias counts every node it copies)");
    if (stack_.size() + a.height > limits_.max_depth)
      throw ConfigError(loc(mark), "nested deeper than " + std::to_string(limits_.max_depth) +
                                       " levels (the limit) where this alias is copied in");
    nodes_ += a.nodes;
    finish(ConfigNode(a.node), YAML::NullAnchor, a.nodes, a.height);
  }

  void OnScalar(const YAML::Mark& mark, const std::string& tag, YAML::anchor_t anchor,
                const std::string& value) override {
    count(mark);
    finish(ConfigNode::scalar(value, loc(mark), tag == "!"), anchor, 1, 0);
  }

  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                       YAML::EmitterStyle::value) override {
    open(ConfigNode::sequence(loc(mark)), mark, anchor);
  }
  void OnSequenceEnd() override { close(); }

  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                  YAML::EmitterStyle::value) override {
    open(ConfigNode::map(loc(mark)), mark, anchor);
  }
  void OnMapEnd() override { close(); }

 private:
  struct Frame {
    ConfigNode node;
    YAML::anchor_t anchor = YAML::NullAnchor;
    std::size_t nodes = 1;   // nodes in this subtree so far, itself included
    std::size_t height = 1;  // levels of collections in this subtree, itself included
    bool have_key = false;
    std::string key;
    SourceLoc key_loc;
    std::unordered_map<std::string, int> seen;  // key -> line of its first occurrence
  };
  struct Anchored {
    ConfigNode node;
    std::size_t nodes = 1, height = 0;
  };

  SourceLoc loc(const YAML::Mark& m) const { return loc_of(m, file_, ov_); }

  void count(const YAML::Mark& mark) {
    if (++nodes_ > limits_.max_nodes)
      throw ConfigError(loc(mark), "the YAML has more than " + std::to_string(limits_.max_nodes) +
                                       " nodes (the limit)");
  }

  void open(ConfigNode n, const YAML::Mark& mark, YAML::anchor_t anchor) {
    count(mark);
    if (stack_.size() + 1 > limits_.max_depth)
      throw ConfigError(loc(mark), "nested deeper than " + std::to_string(limits_.max_depth) +
                                       " levels (the limit)");
    Frame f;
    f.node = std::move(n);
    f.anchor = anchor;
    stack_.push_back(std::move(f));
  }

  void close() {
    Frame f = std::move(stack_.back());
    stack_.pop_back();
    if (f.have_key) {  // a key without a value cannot come from the parser, but be safe
      f.node.entries().push_back(ConfigNode::Entry{f.key, f.key_loc, ConfigNode{}});
    }
    finish(std::move(f.node), f.anchor, f.nodes, f.height);
  }

  // A complete node: remember it under its anchor, then hand it to its parent.
  void finish(ConfigNode n, YAML::anchor_t anchor, std::size_t nodes, std::size_t height) {
    if (anchor != YAML::NullAnchor) anchors_[anchor] = Anchored{n, nodes, height};
    if (stack_.empty()) {
      root_ = std::move(n);
      return;
    }
    Frame& p = stack_.back();
    p.nodes += nodes;
    p.height = std::max(p.height, height + 1);
    if (p.node.is_sequence()) {
      p.node.items().push_back(std::move(n));
      return;
    }
    if (!p.have_key) {
      if (!n.is_scalar()) throw ConfigError(n.loc(), "map keys must be plain words");
      const auto [it, fresh] = p.seen.emplace(n.text(), n.loc().line);
      if (!fresh)
        throw ConfigError(
            n.loc(),
            "duplicate key '" + n.text() + "'" +
                (it->second > 0 ? " (first at line " + std::to_string(it->second) + ")" : ""));
      p.key = n.text();
      p.key_loc = n.loc();
      p.have_key = true;
      return;
    }
    p.node.entries().push_back(
        ConfigNode::Entry{std::move(p.key), std::move(p.key_loc), std::move(n)});
    p.key.clear();
    p.key_loc = {};
    p.have_key = false;
  }

  const std::string& file_;
  const std::string& ov_;
  const YamlLimits& limits_;
  std::vector<Frame> stack_;
  std::unordered_map<YAML::anchor_t, Anchored> anchors_;
  std::size_t nodes_ = 0, aliases_ = 0;
  ConfigNode root_;
};

ConfigNode parse_yaml(const std::string& text, const std::string& file, const std::string& ov,
                      const YamlLimits& limits) {
  if (text.size() > limits.max_bytes) {
    SourceLoc l = loc_of(YAML::Mark::null_mark(), file, ov);
    throw ConfigError(l, "the YAML text is " + std::to_string(text.size()) +
                             " bytes, more than the limit of " + std::to_string(limits.max_bytes) +
                             " bytes");
  }
  try {
    // YAML counts a lone CR as a line break too (old Mac line endings), which the parser does not:
    // it would read such a file as one comment line. Lone CRs become LFs, so every line is read
    // and located as written (CR LF stays as it is).
    std::string lf;
    const std::string* src = &text;
    for (std::size_t i = text.find('\r'); i != std::string::npos; i = text.find('\r', i + 1))
      if (i + 1 == text.size() || text[i + 1] != '\n') {
        lf = text;
        for (std::size_t j = 0; j < lf.size(); ++j)
          if (lf[j] == '\r' && (j + 1 == lf.size() || lf[j + 1] != '\n')) lf[j] = '\n';
        src = &lf;
        break;
      }
    std::istringstream in(*src);
    YAML::Parser parser(in);
    TreeBuilder b(file, ov, limits);
    if (!parser.HandleNextDocument(b)) return ConfigNode{};
    ConfigNode root = b.take();
    // One document per text: a second one (after `---`) would otherwise be dropped without a word.
    TreeBuilder second(file, ov, limits);
    if (parser.HandleNextDocument(second)) {
      const ConfigNode extra = second.take();
      SourceLoc l = extra.loc();
      if (l.file.empty() && l.override.empty()) l = loc_of(YAML::Mark::null_mark(), file, ov);
      throw ConfigError(l,
                        "a second YAML document (after '---'): a config holds one document; "
                        "merge the two or remove the separator");
    }
    return root;
  } catch (const YAML::Exception& e) {
    SourceLoc l = loc_of(e.mark, file, ov);
    throw ConfigError(l, "YAML syntax error: " + e.msg);
  }
}

[[noreturn]] void type_error(const ConfigNode& n, const std::string& expected) {
  std::string got = n.type_name();
  if (n.is_scalar()) got += " '" + n.text() + "'";
  throw ConfigError(n.loc(), "expected " + expected + ", got " + got);
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

}  // namespace

ConfigNode ConfigNode::parse(const std::string& text, const std::string& file,
                             const YamlLimits& limits) {
  return parse_yaml(text, file, "", limits);
}

ConfigNode ConfigNode::load_file(const std::string& path, const YamlLimits& limits) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(SourceLoc{path, 0, 0, ""}, "cannot read the file");
  // Refuse an oversized file before reading it into memory.
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec && size > limits.max_bytes)
    throw ConfigError(SourceLoc{path, 0, 0, ""},
                      "the file is " + std::to_string(size) + " bytes, more than the limit of " +
                          std::to_string(limits.max_bytes) + " bytes for a YAML file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse(ss.str(), path, limits);
}

ConfigNode ConfigNode::parse_value(const std::string& text, const SourceLoc& loc) {
  ConfigNode n =
      parse_yaml(text, "", loc.override.empty() ? loc.describe() : loc.override, YamlLimits{});
  return n;
}

std::string ConfigNode::type_name() const {
  switch (type_) {
    case Type::Null:
      return "nothing (null)";
    case Type::Scalar:
      return "a scalar";
    case Type::Sequence:
      return "a list";
    case Type::Map:
      return "a map";
  }
  return "?";
}

const std::string& ConfigNode::text() const {
  if (type_ != Type::Scalar) type_error(*this, "a scalar");
  return scalar_;
}

double ConfigNode::as_double() const {
  if (type_ != Type::Scalar || quoted_) type_error(*this, "a number");
  const std::string l = lower(scalar_);
  if (l == ".inf" || l == "+.inf" || l == "inf") return INFINITY;
  if (l == "-.inf" || l == "-inf") return -INFINITY;
  if (l == ".nan" || l == "nan") type_error(*this, "a number (not NaN)");
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(scalar_.c_str(), &end);
  if (scalar_.empty() || end != scalar_.c_str() + scalar_.size() || errno == ERANGE)
    type_error(*this, "a number");
  return v;
}

std::int64_t ConfigNode::as_int() const {
  if (type_ != Type::Scalar || quoted_) type_error(*this, "an integer");
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(scalar_.c_str(), &end, 10);
  if (scalar_.empty() || end != scalar_.c_str() + scalar_.size() || errno == ERANGE)
    type_error(*this, "an integer");
  return v;
}

bool ConfigNode::as_bool() const {
  if (type_ != Type::Scalar || quoted_) type_error(*this, "true or false");
  const std::string l = lower(scalar_);
  if (l == "true" || l == "yes" || l == "on") return true;
  if (l == "false" || l == "no" || l == "off") return false;
  type_error(*this, "true or false");
}

std::string ConfigNode::as_string() const {
  if (type_ != Type::Scalar) type_error(*this, "a string");
  return scalar_;
}

const std::vector<ConfigNode::Entry>& ConfigNode::entries() const {
  if (type_ != Type::Map && type_ != Type::Null) type_error(*this, "a map");
  return entries_;
}
std::vector<ConfigNode::Entry>& ConfigNode::entries() {
  if (type_ != Type::Map && type_ != Type::Null) type_error(*this, "a map");
  return entries_;
}

const ConfigNode* ConfigNode::find(std::string_view key) const {
  if (type_ != Type::Map) return nullptr;
  for (const auto& e : entries_)
    if (e.key == key) return &e.value;
  return nullptr;
}
ConfigNode* ConfigNode::find(std::string_view key) {
  if (type_ != Type::Map) return nullptr;
  for (auto& e : entries_)
    if (e.key == key) return &e.value;
  return nullptr;
}

SourceLoc ConfigNode::key_loc(std::string_view key) const {
  if (type_ == Type::Map)
    for (const auto& e : entries_)
      if (e.key == key) return e.key_loc;
  return loc_;
}

ConfigNode& ConfigNode::set(const std::string& key, ConfigNode value, SourceLoc key_loc) {
  if (type_ == Type::Null) type_ = Type::Map;
  if (type_ != Type::Map) type_error(*this, "a map");
  for (auto& e : entries_)
    if (e.key == key) {
      e.value = std::move(value);
      if (!key_loc.describe().empty() && (key_loc.line > 0 || !key_loc.override.empty()))
        e.key_loc = std::move(key_loc);
      return e.value;
    }
  entries_.push_back(Entry{key, std::move(key_loc), std::move(value)});
  return entries_.back().value;
}

bool ConfigNode::erase(std::string_view key) {
  if (type_ != Type::Map) return false;
  const auto it =
      std::find_if(entries_.begin(), entries_.end(), [&](const Entry& e) { return e.key == key; });
  if (it == entries_.end()) return false;
  entries_.erase(it);
  return true;
}

const std::vector<ConfigNode>& ConfigNode::items() const {
  if (type_ != Type::Sequence) type_error(*this, "a list");
  return items_;
}
std::vector<ConfigNode>& ConfigNode::items() {
  if (type_ != Type::Sequence) type_error(*this, "a list");
  return items_;
}
void ConfigNode::push_back(ConfigNode value) {
  if (type_ == Type::Null) type_ = Type::Sequence;
  if (type_ != Type::Sequence) type_error(*this, "a list");
  items_.push_back(std::move(value));
}

const ConfigNode* ConfigNode::at_path(std::string_view dotted) const {
  const ConfigNode* n = this;
  std::size_t start = 0;
  while (n && start <= dotted.size()) {
    const std::size_t dot = dotted.find('.', start);
    const std::string_view part =
        dotted.substr(start, dot == std::string_view::npos ? std::string_view::npos : dot - start);
    n = n->find(part);
    if (dot == std::string_view::npos) break;
    start = dot + 1;
  }
  return n;
}

void ConfigNode::merge(const ConfigNode& over) {
  if (type_ == Type::Map && over.type_ == Type::Map) {
    for (const auto& e : over.entries_) {
      if (ConfigNode* mine = find(e.key))
        mine->merge(e.value);
      else
        set(e.key, e.value, e.key_loc);
    }
    return;
  }
  *this = over;
}

namespace {
bool needs_quotes(const std::string& s) {
  if (s.empty()) return true;
  // Let yaml-cpp decide for anything unusual by quoting characters YAML treats specially.
  static const std::string special = ":#{}[],&*!|>'\"%@`";
  if (s.find_first_of(special) != std::string::npos) return true;
  if (std::isspace(static_cast<unsigned char>(s.front())) ||
      std::isspace(static_cast<unsigned char>(s.back())))
    return true;
  return s.front() == '-' && s.size() > 1 && s[1] == ' ';
}

void emit(YAML::Emitter& out, const ConfigNode& n) {
  switch (n.type()) {
    case ConfigNode::Type::Null:
      out << YAML::Null;
      break;
    case ConfigNode::Type::Scalar:
      if (n.quoted() || needs_quotes(n.text()))
        out << YAML::DoubleQuoted << n.text();
      else
        out << n.text();
      break;
    case ConfigNode::Type::Sequence: {
      bool flat = true;
      for (const auto& i : n.items()) flat = flat && i.is_scalar();
      if (flat) out << YAML::Flow;
      out << YAML::BeginSeq;
      for (const auto& i : n.items()) emit(out, i);
      out << YAML::EndSeq;
      break;
    }
    case ConfigNode::Type::Map:
      if (n.entries().empty()) out << YAML::Flow;
      out << YAML::BeginMap;
      for (const auto& e : n.entries()) {
        out << YAML::Key << e.key << YAML::Value;
        emit(out, e.value);
      }
      out << YAML::EndMap;
      break;
  }
}
}  // namespace

std::string ConfigNode::to_yaml() const {
  YAML::Emitter out;
  emit(out, *this);
  std::string s = out.c_str();
  if (s.empty() || s.back() != '\n') s += '\n';
  return s;
}

}  // namespace skillab
