// Private to the scenario layer: yaml-cpp stays out of the public headers.
// Strict reading of YAML configuration: every error names `file:line:col`, the key path
// (e.g. `contacts[2].normal`) and what is wrong. Unknown and duplicate keys are errors,
// not silently ignored; every number must be finite. Used for grasp files and scenes.
#pragma once

#include <array>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>
#include <Eigen/Core>

#include "handsim/scenario/load_error.h"

namespace handsim::scenario {

// A node of a parsed document, with its file name and key path for error messages.
// At most this many bytes are read of a file: a shipped scene is 3 kB, and yaml-cpp takes
// about a second per megabyte.
inline constexpr std::size_t kMaxFileBytes = 1u << 20;
// Longer keys are no known key: they are cut in the message.
inline constexpr std::size_t kMaxKeyLength = 64;

// A number as %.6g, for messages (never hundreds of digits).
std::string format_number(double v);
// `s` cut to a length a message can show, saying how long it was.
std::string cut_for_message(const std::string& s);

class YamlNode {
 public:
  // Parses `text` (named `file` in messages). Throws LoadError on a syntax error or an
  // empty document.
  static YamlNode parse(const std::string& text, const std::string& file);
  // Reads and parses a file. Throws LoadError if it cannot be read.
  static YamlNode load_file(const std::string& path);
  // Applies `--set` overrides (`a.b[2].c=VALUE`, VALUE in YAML, lists 1-based) to the
  // document before it is read; errors at an overridden key then name the override.
  // Throws LoadError on a malformed override or a path through a non-mapping.
  void apply_overrides(const std::vector<std::string>& overrides);
  // Where the mapping at top-level `key` has a `file` key: reads that YAML file (a path
  // relative to this document's directory) and gives the mapping every key of the file
  // that it lacks: its own keys win. The `file` key goes. Errors inside the included
  // values name the included file. Throws LoadError if the file cannot be read or is
  // not a mapping (at `key.file`).
  void include_file(const char* key);

  const std::string& path() const { return path_; }
  const YAML::Node& raw() const { return node_; }

  // Mappings.
  void require_map() const;
  // Every key must be one of `allowed`, and appear once.
  void check_keys(const std::vector<const char*>& allowed) const;
  bool has(const char* key) const;
  YamlNode at(const char* key) const;  // throws if missing
  std::optional<YamlNode> find(const char* key) const;

  // Scalars and lists.
  double as_double() const;  // finite
  int as_int() const;
  bool as_bool() const;
  std::string as_string() const;
  // The scalar as the path of a regular file, relative to the directory of the file this
  // node is in (an absolute path stays); an error if there is no such file.
  std::filesystem::path as_file_path() const;
  // The enum whose name (names[value]) the scalar is; an error lists the names.
  template <typename Enum, std::size_t N>
  Enum as_enum(const std::array<const char*, N>& names) const {
    return static_cast<Enum>(choice_index(names.data(), N));
  }
  std::vector<YamlNode> as_list() const;
  Eigen::VectorXd as_vector(int size) const;  // a list of exactly `size` finite numbers

  // Range checks that report at this node.
  double as_positive() const;  // > 0
  // `unit`, if given, follows the range in the message ("must be in [1e-05, 1000] kg").
  double as_in(double lo, double hi, bool lo_open, bool hi_open, const char* unit = nullptr) const;

  [[noreturn]] void error(const std::string& what) const;

 private:
  // Values taken from included files, with the file each came from (include_file()).
  using Included = std::vector<std::pair<YAML::Node, std::shared_ptr<const std::string>>>;
  YamlNode(YAML::Node node, std::shared_ptr<const std::string> file, std::string path,
           std::shared_ptr<std::vector<std::string>> overridden,
           std::shared_ptr<Included> included);
  // A node below this one: in this node's file unless it is a value from an included one.
  YamlNode child(const YAML::Node& node, std::string path) const;
  int choice_index(const char* const* names, std::size_t count) const;
  std::string where() const;  // file:line:col
  std::string shown() const;  // the scalar, quoted and cut, for messages
  std::string child_path(const std::string& key) const;

  YAML::Node node_;
  std::shared_ptr<const std::string> file_;
  std::string path_;
  std::shared_ptr<std::vector<std::string>> overridden_;  // paths set by --set
  std::shared_ptr<Included> included_;
};

}  // namespace handsim::scenario
