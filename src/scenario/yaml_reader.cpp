#include "yaml_reader.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <string_view>

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>

#include "bounded_read.h"

namespace handsim::scenario {

YamlNode::YamlNode(YAML::Node node, std::shared_ptr<const std::string> file, std::string path,
                   std::shared_ptr<std::vector<std::string>> overridden,
                   std::shared_ptr<Included> included)
    : node_(std::move(node)),
      file_(std::move(file)),
      path_(std::move(path)),
      overridden_(std::move(overridden)),
      included_(std::move(included)) {}

YamlNode YamlNode::child(const YAML::Node& node, std::string path) const {
  std::shared_ptr<const std::string> file = file_;
  for (const auto& [value, from] : *included_)
    if (value.is(node)) file = from;
  return YamlNode(node, file, std::move(path), overridden_, included_);
}

namespace {

std::string position(const std::string& file, const YAML::Mark& m) {
  return file + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
}

// YAML 1.2 core schema, plain scalars only (a quoted "10" is a string).
// Integers: [-+]?[0-9]+ (decimal, leading zeros allowed), 0o[0-7]+, 0x[0-9a-fA-F]+.
std::optional<long long> core_integer(const std::string& s) {
  std::string_view v = s;
  int base = 10;
  bool negative = false;
  if (v.size() > 2 && v[0] == '0' && (v[1] == 'o' || v[1] == 'x')) {
    base = v[1] == 'o' ? 8 : 16;
    v.remove_prefix(2);
  } else if (!v.empty() && (v[0] == '-' || v[0] == '+')) {
    negative = v[0] == '-';
    v.remove_prefix(1);
  }
  if (v.empty()) return std::nullopt;
  unsigned long long u = 0;
  const auto r = std::from_chars(v.data(), v.data() + v.size(), u, base);
  if (r.ec != std::errc() || r.ptr != v.data() + v.size()) return std::nullopt;
  if (u > static_cast<unsigned long long>(std::numeric_limits<long long>::max()))
    return std::nullopt;
  return negative ? -static_cast<long long>(u) : static_cast<long long>(u);
}

// Floats: [-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)?, and [-+]?.inf, .nan in
// three spellings each; or an integer of the core schema.
std::optional<double> core_number(const std::string& s) {
  if (auto i = core_integer(s)) {
    if (s.size() > 1 && (s[1] == 'o' || s[1] == 'x')) return static_cast<double>(*i);
  }
  std::string_view v = s;
  std::string_view body = v;
  if (!body.empty() && (body[0] == '-' || body[0] == '+')) body.remove_prefix(1);
  for (std::string_view inf : {".inf", ".Inf", ".INF"})
    if (body == inf) return v[0] == '-' ? -HUGE_VAL : HUGE_VAL;
  for (std::string_view nan : {".nan", ".NaN", ".NAN"})
    if (v == nan) return NAN;
  std::size_t k = 0, digits = 0;
  auto run = [&] {
    std::size_t n = 0;
    while (k < body.size() && body[k] >= '0' && body[k] <= '9') ++k, ++n;
    return n;
  };
  digits += run();
  if (k < body.size() && body[k] == '.') {
    ++k;
    digits += run();
  }
  if (digits == 0) return std::nullopt;
  if (k < body.size() && (body[k] == 'e' || body[k] == 'E')) {
    ++k;
    if (k < body.size() && (body[k] == '-' || body[k] == '+')) ++k;
    if (run() == 0) return std::nullopt;
  }
  if (k != body.size()) return std::nullopt;
  double d = 0;
  // from_chars takes no '+'; the text is checked above, so a range error is the only one.
  const std::string_view num = v[0] == '+' ? v.substr(1) : v;
  const auto r = std::from_chars(num.data(), num.data() + num.size(), d);
  if (r.ec == std::errc::result_out_of_range) return std::nullopt;
  return d;
}

bool quoted(const YAML::Node& n) { return n.Tag() == "!"; }

// Keeps where the last document started; ignores its content.
struct DocumentStart : YAML::EventHandler {
  YAML::Mark mark;
  void OnDocumentStart(const YAML::Mark& m) override { mark = m; }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

}  // namespace

std::string format_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string cut_for_message(const std::string& s) {
  constexpr std::size_t kMaxShown = 60;
  if (s.size() <= kMaxShown) return s;
  return s.substr(0, kMaxShown) + "... (" + std::to_string(s.size()) + " characters)";
}

YamlNode YamlNode::parse(const std::string& text_in, const std::string& file) {
  auto name = std::make_shared<const std::string>(file);
  // YAML takes a lone CR as a line break; yaml-cpp does not. As LF, lines count the same.
  std::string text = text_in;
  for (std::size_t i = 0; i < text.size(); ++i)
    if (text[i] == '\r' && (i + 1 == text.size() || text[i + 1] != '\n')) text[i] = '\n';
  YAML::Node root;
  std::optional<YAML::Mark> second;
  try {
    root = YAML::Load(text);
    // yaml-cpp's LoadAll can loop for ever on a broken stream: look for a second document
    // with exactly two calls of the parser.
    std::istringstream stream(text);
    YAML::Parser parser(stream);
    DocumentStart start;
    if (parser.HandleNextDocument(start) && parser.HandleNextDocument(start)) second = start.mark;
  } catch (const YAML::DeepRecursion& e) {
    throw LoadError(position(file, e.mark) + ": YAML nesting deeper than " +
                    std::to_string(e.depth() - 1) + " levels");
  } catch (const YAML::ParserException& e) {
    throw LoadError(position(file, e.mark) + ": YAML syntax error: " + e.msg);
  }
  if (second)
    throw LoadError(position(file, *second) +
                    ": a second YAML document (after '---'): a file holds one");
  if (!root || root.IsNull()) throw LoadError(file + ":1:1: the document is empty");
  return YamlNode(root, name, "", std::make_shared<std::vector<std::string>>(),
                  std::make_shared<Included>());
}

YamlNode YamlNode::load_file(const std::string& path) {
  return parse(read_bounded(path, kMaxFileBytes), path);
}

std::string YamlNode::where() const {
  // A value from --set has no place in the file: name the override instead.
  for (const std::string& o : *overridden_)
    if (path_ == o || path_.rfind(o + ".", 0) == 0 || path_.rfind(o + "[", 0) == 0)
      return "--set " + o;
  // An override below this node: name it too (alone if --set created this node).
  std::string below;
  for (const std::string& o : *overridden_)
    if (path_.empty() || o.rfind(path_ + ".", 0) == 0 || o.rfind(path_ + "[", 0) == 0) below = o;
  const YAML::Mark m = node_.Mark();
  if (m.line < 0 && !below.empty()) return "--set " + below;
  const int line = m.line >= 0 ? m.line + 1 : 1;
  const int col = m.column >= 0 ? m.column + 1 : 1;
  return *file_ + ":" + std::to_string(line) + ":" + std::to_string(col) +
         (below.empty() || path_.empty() ? "" : " (after --set " + below + ")");
}

void YamlNode::apply_overrides(const std::vector<std::string>& overrides) {
  for (const std::string& o : overrides) {
    const auto eq = o.find('=');
    if (eq == std::string::npos || eq == 0)
      throw LoadError("--set " + cut_for_message(o) +
                      ": expected KEY=VALUE, e.g. physics.time_step=0.002");
    const std::string path = o.substr(0, eq);
    YAML::Node value;
    try {
      value = YAML::Load(o.substr(eq + 1));
    } catch (const YAML::Exception& e) {
      throw LoadError("--set " + cut_for_message(path) + ": value is not YAML: " + e.msg);
    }
    // Walk `a.b[2].c`, creating mapping keys (the strict reader rejects unknown ones).
    std::vector<YAML::Node> chain{node_};
    std::string canonical;
    std::size_t pos = 0;
    while (pos <= path.size()) {
      const std::size_t dot = path.find('.', pos);
      std::string part = path.substr(pos, dot == std::string::npos ? std::string::npos : dot - pos);
      int index = 0;  // 0: no index
      if (const auto br = part.find('['); br != std::string::npos) {
        // One index, [N] with N a whole number from 1, closing the part.
        const std::string digits = part.substr(br + 1, part.size() - br - 2);
        const bool ok = part.back() == ']' && !digits.empty() && digits.size() <= 6 &&
                        std::all_of(digits.begin(), digits.end(),
                                    [](char c) { return c >= '0' && c <= '9'; }) &&
                        digits[0] != '0';
        if (!ok)
          throw LoadError("--set " + cut_for_message(path) + ": malformed index '" +
                          cut_for_message(part.substr(br)) +
                          "': one [N] per name, list items count from 1");
        index = std::stoi(digits);
        part = part.substr(0, br);
      }
      if (part.empty()) throw LoadError("--set " + cut_for_message(path) + ": empty key");
      YAML::Node parent = chain.back();
      if (!parent.IsMap())
        throw LoadError("--set " + cut_for_message(path) + ": '" + cut_for_message(canonical) +
                        "' is not a mapping");
      canonical += (canonical.empty() ? "" : ".") + part;
      // A key the file lacks, with more of the path to come, becomes a mapping (the strict
      // reader still rejects it if it is not a known key).
      const bool last = dot == std::string::npos;
      if (!last && index == 0 && (!parent[part] || parent[part].IsNull()))
        parent[part] = YAML::Node(YAML::NodeType::Map);
      // Copy-construct only: assigning to a YAML::Node that refers into the tree would
      // overwrite that part of the tree.
      const YAML::Node child = parent[part];
      if (index > 0) {
        if (!child.IsSequence() || index > static_cast<int>(child.size()))
          throw LoadError("--set " + cut_for_message(path) + ": '" + cut_for_message(canonical) +
                          "' has no item " + std::to_string(index));
        canonical += "[" + std::to_string(index) + "]";
        chain.push_back(child[index - 1]);
      } else {
        chain.push_back(child);
      }
      if (dot == std::string::npos) break;
      pos = dot + 1;
    }
    chain.back() = value;  // the one assignment: it writes the value into the tree
    overridden_->push_back(canonical);
  }
}

std::filesystem::path YamlNode::as_file_path() const {
  const std::filesystem::path given = as_string();
  const std::filesystem::path path =
      given.is_absolute() ? given : std::filesystem::path(*file_).parent_path() / given;
  // A regular file only: a FIFO would block the load until something writes to it.
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    error(path.string() + ": " +
          (std::filesystem::exists(path, ec) ? "not a regular file" : "no such file"));
  return path.lexically_normal();
}

void YamlNode::include_file(const char* key) {
  const std::optional<YamlNode> section = find(key);
  if (!section || !section->node_.IsMap()) return;
  const std::optional<YamlNode> name = section->find("file");
  if (!name) return;
  const std::filesystem::path path = name->as_file_path();
  std::optional<YamlNode> included;
  try {
    included = load_file(path.string());
  } catch (const LoadError& e) {
    name->error(e.what());
  }
  if (!included->node_.IsMap()) name->error(path.string() + ": expected a mapping");
  YAML::Node target = section->node_;
  for (auto it = included->node_.begin(); it != included->node_.end(); ++it) {
    if (!it->first.IsScalar()) included->error("expected names as keys");
    const std::string k = it->first.Scalar();
    if (k == "file") continue;  // no chains of includes
    if (!target[k]) {
      target[k] = it->second;
      included_->emplace_back(it->second, included->file_);
    }
  }
  target.remove("file");
}

std::string YamlNode::child_path(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

void YamlNode::error(const std::string& what) const {
  if (path_.empty()) throw LoadError(where() + ": " + what);
  throw LoadError(where() + ": key '" + path_ + "': " + what);
}

void YamlNode::require_map() const {
  if (!node_.IsMap()) error("expected a mapping of keys to values");
}

void YamlNode::check_keys(const std::vector<const char*>& allowed) const {
  require_map();
  std::set<std::string> seen;
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const YamlNode key = child(it->first, path_);
    if (!it->first.IsScalar()) key.error("a key must be a plain name");
    const std::string name = it->first.Scalar();
    if (name.size() > kMaxKeyLength)
      key.error("a key of " + std::to_string(name.size()) + " characters is no known key");
    bool ok = false;
    for (const char* a : allowed) ok = ok || name == a;
    const YamlNode at_key = child(it->first, child_path(name));
    if (!ok) {
      std::string list;
      for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
      at_key.error("unknown key (expected one of: " + list + ")");
    }
    if (!seen.insert(name).second) at_key.error("duplicate key");
  }
}

bool YamlNode::has(const char* key) const {
  require_map();
  return static_cast<bool>(node_[key]);
}

std::optional<YamlNode> YamlNode::find(const char* key) const {
  require_map();
  const YAML::Node child = node_[key];
  if (!child) return std::nullopt;
  return this->child(child, child_path(key));
}

YamlNode YamlNode::at(const char* key) const {
  auto child = find(key);
  if (!child) error(std::string("missing required key '") + key + "'");
  return *child;
}

double YamlNode::as_double() const {
  if (!node_.IsScalar()) error("expected a number");
  const std::optional<double> v = quoted(node_) ? std::nullopt : core_number(node_.Scalar());
  if (!v) error("expected a number, got " + shown());
  if (!std::isfinite(*v)) error("expected a finite number, got " + shown());
  return *v;
}

int YamlNode::as_int() const {
  if (!node_.IsScalar()) error("expected an integer");
  const std::optional<long long> v = quoted(node_) ? std::nullopt : core_integer(node_.Scalar());
  if (!v) error("expected an integer, got " + shown());
  if (*v < std::numeric_limits<int>::min() || *v > std::numeric_limits<int>::max())
    error("integer out of range, got " + shown());
  return static_cast<int>(*v);
}

bool YamlNode::as_bool() const {
  if (!node_.IsScalar()) error("expected true or false");
  const std::string& v = node_.Scalar();
  if (!quoted(node_)) {
    if (v == "true" || v == "True" || v == "TRUE") return true;
    if (v == "false" || v == "False" || v == "FALSE") return false;
  }
  error("expected true or false, got " + shown());
}

std::string YamlNode::shown() const {
  const std::string v = "'" + cut_for_message(node_.Scalar()) + "'";
  return quoted(node_) ? "the string " + v : v;
}

std::string YamlNode::as_string() const {
  if (!node_.IsScalar()) error("expected a string");
  return node_.Scalar();
}

int YamlNode::choice_index(const char* const* names, std::size_t count) const {
  const std::string v = as_string();
  std::string list;
  for (std::size_t i = 0; i < count; ++i) {
    if (v == names[i]) return static_cast<int>(i);
    list += std::string(list.empty() ? "" : ", ") + names[i];
  }
  error("expected one of " + list + ", got " + shown());
}

std::vector<YamlNode> YamlNode::as_list() const {
  if (!node_.IsSequence()) error("expected a list");
  std::vector<YamlNode> items;
  for (std::size_t i = 0; i < node_.size(); ++i)
    items.push_back(child(node_[i], path_ + "[" + std::to_string(i + 1) + "]"));
  return items;
}

Eigen::VectorXd YamlNode::as_vector(int size) const {
  if (!node_.IsSequence() || static_cast<int>(node_.size()) != size)
    error("expected a list of " + std::to_string(size) + " numbers");
  Eigen::VectorXd v(size);
  const auto items = as_list();
  for (int i = 0; i < size; ++i) v(i) = items[i].as_double();
  return v;
}

double YamlNode::as_positive() const {
  const double v = as_double();
  if (!(v > 0)) error("must be positive, got " + cut_for_message(node_.Scalar()));
  return v;
}

double YamlNode::as_in(double lo, double hi, bool lo_open, bool hi_open, const char* unit) const {
  const double v = as_double();
  const bool ok = (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  if (!ok) {
    std::ostringstream range;
    range << (lo_open ? "(" : "[") << format_number(lo) << ", " << format_number(hi)
          << (hi_open ? ")" : "]");
    if (unit != nullptr) range << " " << unit;
    error("must be in " + range.str() + ", got " + cut_for_message(node_.Scalar()));
  }
  return v;
}

}  // namespace handsim::scenario
