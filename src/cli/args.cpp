#include "args.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace handsim::cli {

Args::Args(int argc, const char* const* argv) : items_(argv, argv + argc), used_(argc, false) {}

std::vector<std::string> Args::values(const std::string& name) {
  std::vector<std::string> out;
  const std::string eq = name + "=";
  for (std::size_t i = 0; i < items_.size(); ++i) {
    if (used_[i]) continue;
    if (items_[i] == name) {
      if (i + 1 >= items_.size()) throw UsageError(name + " needs a value");
      used_[i] = used_[i + 1] = true;
      out.push_back(items_[i + 1]);
      ++i;
    } else if (items_[i].rfind(eq, 0) == 0) {
      used_[i] = true;
      out.push_back(items_[i].substr(eq.size()));
    }
  }
  return out;
}

std::optional<std::string> Args::value(const std::string& name) {
  auto all = values(name);
  if (all.empty()) return std::nullopt;
  return all.back();
}

bool Args::flag(const std::string& name) {
  bool found = false;
  for (std::size_t i = 0; i < items_.size(); ++i) {
    if (!used_[i] && items_[i] == name) used_[i] = found = true;
  }
  return found;
}

std::optional<double> Args::number(const std::string& name) {
  auto v = value(name);
  if (!v) return std::nullopt;
  return parse_number(*v, name);
}

std::optional<long> Args::integer(const std::string& name, long min) {
  auto v = value(name);
  if (!v) return std::nullopt;
  const long n = parse_integer(*v, name);
  if (n < min) throw UsageError(name + " must be at least " + std::to_string(min));
  return n;
}

std::vector<std::string> Args::positional(std::size_t min_count, std::size_t max_count) {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < items_.size(); ++i) {
    if (used_[i]) continue;
    if (items_[i].size() > 1 && items_[i][0] == '-')
      throw UsageError("unknown option " + items_[i]);
    out.push_back(items_[i]);
  }
  if (out.size() < min_count) throw UsageError("missing argument");
  if (out.size() > max_count) throw UsageError("unexpected argument " + out[max_count]);
  return out;
}

double parse_number(const std::string& text, const std::string& what) {
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno != 0 || !std::isfinite(v))
    throw UsageError(what + ": expected a finite number, got '" + text + "'");
  return v;
}

long parse_integer(const std::string& text, const std::string& what) {
  errno = 0;
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || end != text.c_str() + text.size() || errno != 0)
    throw UsageError(what + ": expected an integer, got '" + text + "'");
  return v;
}

}  // namespace handsim::cli
