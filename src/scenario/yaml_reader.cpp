#include "handsim/scenario/yaml_reader.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace handsim::scenario {

YamlNode::YamlNode(YAML::Node node, std::shared_ptr<const std::string> file, std::string path,
                   std::shared_ptr<std::vector<std::string>> overridden)
    : node_(std::move(node)),
      file_(std::move(file)),
      path_(std::move(path)),
      overridden_(std::move(overridden)) {}

YamlNode YamlNode::parse(const std::string& text, const std::string& file) {
  auto name = std::make_shared<const std::string>(file);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw LoadError(file + ":" + std::to_string(e.mark.line + 1) + ":" +
                    std::to_string(e.mark.column + 1) + ": YAML syntax error: " + e.msg);
  }
  if (!root || root.IsNull()) throw LoadError(file + ":1:1: the document is empty");
  return YamlNode(root, name, "", std::make_shared<std::vector<std::string>>());
}

YamlNode YamlNode::load_file(const std::string& path) {
  // A directory opens as an empty stream on Linux: it would read as an empty document.
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw LoadError(path + ": cannot open file: it is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw LoadError(path + ": cannot open file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw LoadError(path + ": read error");
  return parse(text.str(), path);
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
      throw LoadError("--set " + o + ": expected KEY=VALUE, e.g. physics.time_step=0.002");
    const std::string path = o.substr(0, eq);
    YAML::Node value;
    try {
      value = YAML::Load(o.substr(eq + 1));
    } catch (const YAML::Exception& e) {
      throw LoadError("--set " + path + ": value is not YAML: " + e.msg);
    }
    // Walk `a.b[2].c`, creating mapping keys (the strict reader rejects unknown ones).
    std::vector<YAML::Node> chain{node_};
    std::string canonical;
    std::size_t pos = 0;
    while (pos <= path.size()) {
      const std::size_t dot = path.find('.', pos);
      std::string part = path.substr(pos, dot == std::string::npos ? std::string::npos : dot - pos);
      int index = 0;
      if (const auto br = part.find('['); br != std::string::npos) {
        if (part.back() != ']') throw LoadError("--set " + path + ": malformed index");
        try {
          index = std::stoi(part.substr(br + 1, part.size() - br - 2));
        } catch (const std::exception&) {
          throw LoadError("--set " + path + ": malformed index");
        }
        part = part.substr(0, br);
      }
      if (part.empty()) throw LoadError("--set " + path + ": empty key");
      YAML::Node parent = chain.back();
      if (!parent.IsMap()) throw LoadError("--set " + path + ": '" + canonical + "' is not a mapping");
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
          throw LoadError("--set " + path + ": '" + canonical + "' has no item " + std::to_string(index));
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

void YamlNode::check_keys(std::initializer_list<const char*> allowed) const {
  require_map();
  std::set<std::string> seen;
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const YamlNode key(it->first, file_, path_, overridden_);
    if (!it->first.IsScalar()) key.error("a key must be a plain name");
    const std::string name = it->first.Scalar();
    bool ok = false;
    for (const char* a : allowed) ok = ok || name == a;
    const YamlNode at_key(it->first, file_, child_path(name), overridden_);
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
  return YamlNode(child, file_, child_path(key), overridden_);
}

YamlNode YamlNode::at(const char* key) const {
  auto child = find(key);
  if (!child) error(std::string("missing required key '") + key + "'");
  return *child;
}

double YamlNode::as_double() const {
  if (!node_.IsScalar()) error("expected a number");
  double v = 0;
  try {
    v = node_.as<double>();
  } catch (const YAML::Exception&) {
    error("expected a number, got '" + node_.Scalar() + "'");
  }
  if (!std::isfinite(v)) error("expected a finite number, got '" + node_.Scalar() + "'");
  return v;
}

int YamlNode::as_int() const {
  if (!node_.IsScalar()) error("expected an integer");
  try {
    return node_.as<int>();
  } catch (const YAML::Exception&) {
    error("expected an integer, got '" + node_.Scalar() + "'");
  }
}

bool YamlNode::as_bool() const {
  if (!node_.IsScalar()) error("expected true or false");
  try {
    return node_.as<bool>();
  } catch (const YAML::Exception&) {
    error("expected true or false, got '" + node_.Scalar() + "'");
  }
}

std::string YamlNode::as_string() const {
  if (!node_.IsScalar()) error("expected a string");
  return node_.Scalar();
}

std::string YamlNode::as_choice(std::initializer_list<const char*> choices) const {
  const std::string v = as_string();
  std::string list;
  for (const char* c : choices) {
    if (v == c) return v;
    list += std::string(list.empty() ? "" : ", ") + c;
  }
  error("expected one of " + list + ", got '" + v + "'");
}

std::vector<YamlNode> YamlNode::as_list() const {
  if (!node_.IsSequence()) error("expected a list");
  std::vector<YamlNode> items;
  for (std::size_t i = 0; i < node_.size(); ++i)
    items.emplace_back(YamlNode(node_[i], file_, path_ + "[" + std::to_string(i + 1) + "]", overridden_));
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
  if (!(v > 0)) error("must be positive, got " + node_.Scalar());
  return v;
}

double YamlNode::as_in(double lo, double hi, bool lo_open, bool hi_open) const {
  const double v = as_double();
  const bool ok = (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  if (!ok) {
    std::ostringstream range;
    range << (lo_open ? "(" : "[") << lo << ", " << hi << (hi_open ? ")" : "]");
    error("must be in " + range.str() + ", got " + node_.Scalar());
  }
  return v;
}

double YamlNode::get_double(const char* key, double fallback) const {
  auto child = find(key);
  return child ? child->as_double() : fallback;
}

double YamlNode::get_positive(const char* key, double fallback) const {
  auto child = find(key);
  return child ? child->as_positive() : fallback;
}

}  // namespace handsim::scenario
