// Private to the scenario layer. One list of fields per configuration struct, walked by
// every archive that needs it, in the style of Drake's Serialize(Archive*): the list says
// each key once, with the rule that reads, checks, writes and documents its value.
//
//   template <class Archive>
//   void fields(Archive& a, model::BoxModel& box) {
//     a.field("size", box.size, kSize, Presence::kRequired);
//     a.field("friction", box.friction, kFriction);
//   }
//
// The archives:
//   KeyLister  the keys of a mapping, for the strict unknown/duplicate key check;
//   Reader     from a YamlNode: every error names file:line:col and the key path;
//   Writer     the resolved YAML (every value, defaults included), which Reader reads back;
//   DocWriter  the reference table of docs/scenario-format.md: key, default, allowed.
// Cross-field conditions go in the same list as `a.check(key, ...)`: only Reader runs them.
// Adding a key is one line in its struct's list (and the member in the struct).
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>
#include <Eigen/Core>

#include "yaml_reader.h"

namespace handsim::scenario {

enum class Presence {
  kOptional,   // absent: the struct's default stays
  kRequired,   // absent: an error
  kInputOnly,  // optional, read but never written (an alternative spelling of another key)
};

// The shortest text that reads back as the same double.
std::string shortest(double v);
void emit_vector(YAML::Emitter& out, const Eigen::VectorXd& v);

// ---- Rules: how one value is read, written and described. ----

// A double in a range, stored as the file's value times `scale` (e.g. degrees to rad).
struct Number {
  double lo = -HUGE_VAL, hi = HUGE_VAL;
  bool lo_open = false, hi_open = false;
  const char* unit = nullptr;
  double scale = 1;
  const char* hi_name = nullptr;  // describes hi where it depends on the file ("duration")
  void read(const YamlNode& n, double& v) const;
  void write(YAML::Emitter& out, double v) const { out << shortest(v / scale); }
  std::string describe() const;
};
// > 0, without an upper bound.
struct Positive {
  const char* unit = nullptr;
  void read(const YamlNode& n, double& v) const { v = n.as_positive(); }
  void write(YAML::Emitter& out, double v) const { out << shortest(v); }
  std::string describe() const;
};
struct Integer {
  int lo, hi;
  void read(const YamlNode& n, int& v) const;
  void write(YAML::Emitter& out, int v) const { out << v; }
  std::string describe() const;
};
struct Boolean {
  void read(const YamlNode& n, bool& v) const { v = n.as_bool(); }
  void write(YAML::Emitter& out, bool v) const { out << v; }
  std::string describe() const { return "true or false"; }
};
struct Text {
  void read(const YamlNode& n, std::string& v) const { v = n.as_string(); }
  void write(YAML::Emitter& out, const std::string& v) const { out << v; }
  std::string describe() const { return "text"; }
};
// It names a directory: 1 to 64 letters, digits, '.', '_' or '-', not starting with '.'
// or '-'.
struct PlainName {
  void read(const YamlNode& n, std::string& v) const;
  void write(YAML::Emitter& out, const std::string& v) const { out << v; }
  std::string describe() const;
};
// One of the names of an enum, indexed by its value.
template <typename Enum, std::size_t N>
struct Choice {
  const std::array<const char*, N>& names;
  void read(const YamlNode& n, Enum& v) const { v = n.as_enum<Enum>(names); }
  void write(YAML::Emitter& out, Enum v) const { out << names[static_cast<std::size_t>(v)]; }
  std::string describe() const {
    std::string s;
    for (const char* name : names) s += (s.empty() ? "" : " | ") + std::string(name);
    return s;
  }
};
template <typename Enum, std::size_t N>
Choice<Enum, N> choice(const std::array<const char*, N>& names) {
  return {names};
}
// Three numbers, each within +-`bound` (if given), stored times `scale`.
struct Vector3 {
  double bound = HUGE_VAL;
  const char* unit = nullptr;
  double scale = 1;
  void read(const YamlNode& n, Eigen::Vector3d& v) const;
  void write(YAML::Emitter& out, const Eigen::Vector3d& v) const { emit_vector(out, v / scale); }
  std::string describe() const;
};
// Three numbers, each in [lo, hi].
struct Extent {
  double lo, hi;
  const char* unit = nullptr;
  void read(const YamlNode& n, Eigen::Vector3d& v) const;
  void write(YAML::Emitter& out, const Eigen::Vector3d& v) const { emit_vector(out, v); }
  std::string describe() const;
};
// A direction: not zero; stored normalised if `normalise`.
struct Direction {
  const char* what = "axis";  // for the error: "axis must not be zero"
  bool normalise = true;
  void read(const YamlNode& n, Eigen::Vector3d& v) const;
  void write(YAML::Emitter& out, const Eigen::Vector3d& v) const { emit_vector(out, v); }
  std::string describe() const { return "3 numbers, not all zero"; }
};
struct Vector6 {
  void read(const YamlNode& n, Eigen::Matrix<double, 6, 1>& v) const { v = n.as_vector(6); }
  std::string describe() const { return "6 numbers"; }
};

// ---- Archives ----

// How many items a list may have; `noun` and `why` are for the error ("9 fingers; at
// most 8").
struct Count {
  std::size_t min = 0, max = SIZE_MAX;
  const char* noun = "items";
  const char* why = nullptr;  // appended in parentheses
};

template <typename T>
struct DefaultItem {
  T operator()() const { return T{}; }
};

namespace detail {
template <typename T>
void clear_items(std::vector<T>& v) {
  v.clear();
}
template <typename T, std::size_t N>
void clear_items(std::array<T, N>&) {}
template <typename T>
void put_item(std::vector<T>& v, std::size_t, T&& item) {
  v.push_back(std::move(item));
}
template <typename T, std::size_t N>
void put_item(std::array<T, N>& a, std::size_t i, T&& item) {
  a[i] = std::move(item);
}
// Rule::omit(value): the Writer leaves the key out (e.g. an event's finger, -1 when none).
template <typename Rule, typename T, typename = void>
struct has_omit : std::false_type {};
template <typename Rule, typename T>
struct has_omit<Rule, T,
                std::void_t<decltype(std::declval<const Rule&>().omit(std::declval<const T&>()))>>
    : std::true_type {};
// Rule::doc_default: the table shows this text as the default (a default that is another
// key's value).
template <typename Rule, typename = void>
struct has_doc_default : std::false_type {};
template <typename Rule>
struct has_doc_default<Rule, std::void_t<decltype(std::declval<const Rule&>().doc_default)>>
    : std::true_type {};
template <typename Rule, typename T, typename = void>
struct has_write : std::false_type {};
template <typename Rule, typename T>
struct has_write<Rule, T,
                 std::void_t<decltype(std::declval<const Rule&>().write(
                     std::declval<YAML::Emitter&>(), std::declval<const T&>()))>> : std::true_type {
};
}  // namespace detail

// Every archive has the same members:
//   field(key, value, rule, presence)      one value
//   section(key, visit, presence)          a nested mapping, visit(archive)
//   list(key, items, count, visit, presence, make)
//                                          a list (std::vector or std::array) whose items
//                                          are made by make() and visited by
//                                          visit(archive, item)
//   value(v, rule)                         inside a list item that is one value
//   check(key, why)                        Reader only: why() is "" or the error
//   has(key)                               Reader only: whether the file gives the key
class KeyLister {
 public:
  static constexpr bool kReading = false;
  template <typename T, typename Rule>
  void field(const char* key, T&, const Rule&, Presence = Presence::kOptional) {
    keys_.push_back(key);
  }
  template <typename Visit>
  void section(const char* key, Visit&&, Presence = Presence::kOptional) {
    keys_.push_back(key);
  }
  template <typename Items, typename Visit, typename Make = DefaultItem<typename Items::value_type>>
  void list(const char* key, Items&, Count, Visit&&, Presence = Presence::kOptional, Make = {}) {
    keys_.push_back(key);
  }
  template <typename T, typename Rule>
  void value(T&, const Rule&) {}
  template <typename Check>
  void check(const char*, Check&&) {}
  bool has(const char*) const { return false; }
  const std::vector<const char*>& keys() const { return keys_; }

 private:
  std::vector<const char*> keys_;
};

class Reader {
 public:
  static constexpr bool kReading = true;
  explicit Reader(const YamlNode& node) : node_(node) {}

  // Reads the mapping `node` with `visit`: its keys are checked against the visit's
  // first, then every field is read in the visit's order.
  template <typename Visit>
  static void map(const YamlNode& node, Visit&& visit) {
    KeyLister lister;
    visit(lister);
    node.check_keys(lister.keys());
    Reader reader(node);
    visit(reader);
  }

  template <typename T, typename Rule>
  void field(const char* key, T& v, const Rule& rule, Presence p = Presence::kOptional) {
    if (p == Presence::kRequired) {
      rule.read(node_.at(key), v);
    } else if (auto n = node_.find(key)) {
      rule.read(*n, v);
    }
  }
  template <typename Visit>
  void section(const char* key, Visit&& visit, Presence p = Presence::kOptional) {
    if (p == Presence::kRequired) {
      map(node_.at(key), visit);
    } else if (auto n = node_.find(key)) {
      map(*n, visit);
    }
  }
  // A list of `min` to `max` items, each made by `make()` and read by `visit(archive,
  // item)`: as a mapping if the visit names fields, else as one value. The list replaces
  // the default. While an item is read, `items` holds the items before it.
  template <typename Items, typename Visit, typename Make = DefaultItem<typename Items::value_type>>
  void list(const char* key, Items& items, Count count, Visit&& visit,
            Presence p = Presence::kOptional, Make make = {}) {
    std::optional<YamlNode> n = p == Presence::kRequired ? node_.at(key) : node_.find(key);
    if (!n) return;
    const std::vector<YamlNode> nodes = n->as_list();
    check_count(*n, nodes.size(), count);
    detail::clear_items(items);
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      typename Items::value_type item = make();
      KeyLister lister;
      visit(lister, item);
      if (!lister.keys().empty()) nodes[i].check_keys(lister.keys());
      Reader reader(nodes[i]);
      visit(reader, item);
      detail::put_item(items, i, std::move(item));
    }
  }
  template <typename T, typename Rule>
  void value(T& v, const Rule& rule) {
    rule.read(node_, v);
  }
  // `why()` is "" when the fields read so far are consistent, else the error, reported at
  // `key` (or at the mapping if the key is absent or null).
  template <typename Check>
  void check(const char* key, Check&& why) {
    const std::string problem = why();
    if (problem.empty()) return;
    if (key != nullptr)
      if (auto n = node_.find(key)) n->error(problem);
    node_.error(problem);
  }
  bool has(const char* key) const { return node_.has(key); }
  const YamlNode& node() const { return node_; }

 private:
  static void check_count(const YamlNode& n, std::size_t size, const Count& count);
  const YamlNode& node_;
};

class Writer {
 public:
  static constexpr bool kReading = false;
  explicit Writer(YAML::Emitter& out, bool in_list = false) : out_(out), in_list_(in_list) {}
  ~Writer() {
    if (open_) out_ << YAML::EndMap;
  }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  template <typename T, typename Rule>
  void field(const char* key, T& v, const Rule& rule, Presence p = Presence::kOptional) {
    // A rule without write() reads input only (a file the resolved file replaces).
    if constexpr (detail::has_write<Rule, T>::value) {
      if (p == Presence::kInputOnly) return;
      if constexpr (detail::has_omit<Rule, T>::value)
        if (rule.omit(v)) return;
      open();
      out_ << YAML::Key << key << YAML::Value;
      rule.write(out_, v);
    }
  }
  template <typename Visit>
  void section(const char* key, Visit&& visit, Presence = Presence::kOptional) {
    open();
    out_ << YAML::Key << key << YAML::Value;
    Writer inner(out_, in_list_);
    inner.open();
    visit(inner);
  }
  // Items that are mappings go one per line, each in flow style; numbers in one flow list.
  template <typename Items, typename Visit, typename Make = DefaultItem<typename Items::value_type>>
  void list(const char* key, Items& items, Count, Visit&& visit, Presence = Presence::kOptional,
            Make = {}) {
    open();
    out_ << YAML::Key << key << YAML::Value;
    if (std::is_arithmetic_v<typename Items::value_type>) out_ << YAML::Flow;
    out_ << YAML::BeginSeq;
    for (auto& item : items) {
      Writer inner(out_, true);
      visit(inner, item);
    }
    out_ << YAML::EndSeq;
  }
  template <typename T, typename Rule>
  void value(T& v, const Rule& rule) {
    rule.write(out_, v);
  }
  template <typename Check>
  void check(const char*, Check&&) {}
  bool has(const char*) const { return false; }

 private:
  void open() {
    if (open_) return;
    if (in_list_) out_ << YAML::Flow;
    out_ << YAML::BeginMap;
    open_ = true;
  }
  YAML::Emitter& out_;
  bool in_list_;
  bool open_ = false;
};

// One row per key of the reference table: its path (list items as `key[].field`), its
// default as the resolved file writes it, and what it may be.
struct KeyDoc {
  std::string path, default_value, allowed;
};

class DocWriter {
 public:
  static constexpr bool kReading = false;
  DocWriter(std::vector<KeyDoc>& rows, std::string prefix) : rows_(rows), prefix_(prefix) {}

  template <typename T, typename Rule>
  void field(const char* key, T& v, const Rule& rule, Presence p = Presence::kOptional) {
    // No default where the key is required, read only, or left out (as the Writer would).
    std::string shown = p == Presence::kRequired ? "required" : "";
    if constexpr (detail::has_write<Rule, T>::value) {
      bool omitted = p != Presence::kOptional;
      if constexpr (detail::has_omit<Rule, T>::value) omitted = omitted || rule.omit(v);
      if (!omitted) {
        YAML::Emitter out;
        out << YAML::Flow;
        rule.write(out, v);
        shown = out.c_str();
        if (shown == "\"\"") shown.clear();
      }
    }
    if constexpr (detail::has_doc_default<Rule>::value) shown = rule.doc_default;
    rows_.push_back({path(key), shown, rule.describe()});
  }
  template <typename Visit>
  void section(const char* key, Visit&& visit, Presence = Presence::kOptional) {
    DocWriter inner(rows_, path(key) + ".");
    visit(inner);
  }
  template <typename Items, typename Visit, typename Make = DefaultItem<typename Items::value_type>>
  void list(const char* key, Items&, Count count, Visit&& visit, Presence p = Presence::kOptional,
            Make make = {}) {
    rows_.push_back(
        {path(key), p == Presence::kRequired ? "required" : "", "a list of " + count_text(count)});
    typename Items::value_type item = make();
    DocWriter inner(rows_, path(key) + "[]");
    visit(inner, item);
  }
  template <typename T, typename Rule>
  void value(T&, const Rule& rule) {
    rows_.back().allowed += ", each " + rule.describe();
  }
  template <typename Check>
  void check(const char*, Check&&) {}
  bool has(const char*) const { return false; }

 private:
  static std::string count_text(const Count& count);
  std::string path(const char* key) const {
    return prefix_.empty() || prefix_.back() == '.' ? prefix_ + key : prefix_ + "." + key;
  }
  std::vector<KeyDoc>& rows_;
  std::string prefix_;
};

// The reference table as Markdown.
std::string key_table(const std::vector<KeyDoc>& rows);

}  // namespace handsim::scenario
