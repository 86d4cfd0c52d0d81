// ConfigNode: parsing YAML into a tree that remembers where every value came from, and emitting it
// back.
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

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

ConfigNode convert(const YAML::Node& y, const std::string& file, const std::string& ov) {
  const SourceLoc loc = loc_of(y.Mark(), file, ov);
  switch (y.Type()) {
    case YAML::NodeType::Undefined:
    case YAML::NodeType::Null: {
      ConfigNode n;
      n.set_loc(loc);
      return n;
    }
    case YAML::NodeType::Scalar:
      return ConfigNode::scalar(y.Scalar(), loc, y.Tag() == "!");
    case YAML::NodeType::Sequence: {
      ConfigNode n = ConfigNode::sequence(loc);
      for (const auto& item : y) n.push_back(convert(item, file, ov));
      return n;
    }
    case YAML::NodeType::Map: {
      ConfigNode n = ConfigNode::map(loc);
      for (const auto& kv : y) {
        const SourceLoc kl = loc_of(kv.first.Mark(), file, ov);
        if (!kv.first.IsScalar()) throw ConfigError(kl, "map keys must be plain words");
        const std::string key = kv.first.Scalar();
        if (n.find(key)) throw ConfigError(kl, "duplicate key '" + key + "'");
        n.set(key, convert(kv.second, file, ov), kl);
      }
      return n;
    }
  }
  return {};
}

ConfigNode parse_yaml(const std::string& text, const std::string& file, const std::string& ov) {
  try {
    const YAML::Node root = YAML::Load(text);
    return convert(root, file, ov);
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

ConfigNode ConfigNode::parse(const std::string& text, const std::string& file) {
  return parse_yaml(text, file, "");
}

ConfigNode ConfigNode::load_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(SourceLoc{path, 0, 0, ""}, "cannot read the file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse(ss.str(), path);
}

ConfigNode ConfigNode::parse_value(const std::string& text, const SourceLoc& loc) {
  ConfigNode n = parse_yaml(text, "", loc.override.empty() ? loc.describe() : loc.override);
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
