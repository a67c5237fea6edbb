// A strict command-line reader: options are taken by name, anything left over that looks
// like an option is a usage error, and numbers must parse completely.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace handsim::cli {

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Args {
 public:
  Args(int argc, const char* const* argv);  // argv without the program and command names

  // `--name VALUE` or `--name=VALUE`; the last one wins. Throws if the value is missing.
  std::optional<std::string> value(const std::string& name);
  // Every occurrence, in order (for repeatable options).
  std::vector<std::string> values(const std::string& name);
  bool flag(const std::string& name);

  std::optional<double> number(const std::string& name);
  std::optional<long> integer(const std::string& name, long min);

  // What is left must be `count` positional arguments; unknown options are errors.
  std::vector<std::string> positional(std::size_t min_count, std::size_t max_count);

 private:
  std::vector<std::string> items_;
  std::vector<bool> used_;
};

double parse_number(const std::string& text, const std::string& what);
long parse_integer(const std::string& text, const std::string& what);

}  // namespace handsim::cli
