#include "fields.h"
#include "handsim/model/tolerances.h"

#include <algorithm>
#include <charconv>

namespace handsim::scenario {

std::string shortest(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

void emit_vector(YAML::Emitter& out, const Eigen::VectorXd& v) {
  out << YAML::Flow << YAML::BeginSeq;
  for (double x : v) out << shortest(x);
  out << YAML::EndSeq;
}

namespace {

std::string range_text(double lo, double hi, bool lo_open, bool hi_open, const char* unit,
                       const char* hi_name = nullptr) {
  std::string s = std::string(lo_open ? "(" : "[") + format_number(lo) + ", " +
                  (hi_name != nullptr ? hi_name : format_number(hi)) + (hi_open ? ")" : "]");
  if (unit != nullptr) s += std::string(" ") + unit;
  return s;
}

std::string unit_suffix(const char* unit) {
  return unit != nullptr ? std::string(" ") + unit : std::string();
}

}  // namespace

void Number::read(const YamlNode& n, double& v) const {
  v = n.as_in(lo, hi, lo_open, hi_open, unit) * scale;
}

std::string Number::describe() const {
  if (lo == -HUGE_VAL && hi == HUGE_VAL) return "a number" + unit_suffix(unit);
  return range_text(lo, hi, lo_open, hi_open, unit, hi_name);
}

std::string Positive::describe() const { return "> 0" + unit_suffix(unit); }

void Integer::read(const YamlNode& n, int& v) const {
  v = n.as_int();
  if (v < lo || v > hi)
    n.error("must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

std::string Integer::describe() const {
  return "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
}

namespace {
constexpr std::size_t kMaxNameLength = 64;
}  // namespace

void PlainName::read(const YamlNode& n, std::string& v) const {
  v = n.as_string();
  const bool chars_ok = std::all_of(v.begin(), v.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
           c == '_' || c == '-';
  });
  if (v.empty() || v.size() > kMaxNameLength || !chars_ok || v[0] == '.' || v[0] == '-')
    n.error(
        "must be a plain name of 1 to " + std::to_string(kMaxNameLength) +
        " letters, digits, '.', '_' or '-', not starting with '.' or '-' (it names a directory)");
}

std::string PlainName::describe() const {
  return "1 to " + std::to_string(kMaxNameLength) +
         " of a-z A-Z 0-9 . _ -, not starting with . or -";
}

void Vector3::read(const YamlNode& n, Eigen::Vector3d& v) const {
  v = n.as_vector(3);
  if (!(v.cwiseAbs().maxCoeff() <= bound))
    n.error("every coordinate must be within +-" + format_number(bound) + unit_suffix(unit));
  v *= scale;
}

std::string Vector3::describe() const {
  if (bound == HUGE_VAL) return "3 numbers" + unit_suffix(unit);
  return "3 numbers within +-" + format_number(bound) + unit_suffix(unit);
}

void Extent::read(const YamlNode& n, Eigen::Vector3d& v) const {
  v = n.as_vector(3);
  if (!(v.minCoeff() >= lo && v.maxCoeff() <= hi))
    n.error("every component must be in " + range_text(lo, hi, false, false, unit));
}

std::string Extent::describe() const {
  return "3 numbers in " + range_text(lo, hi, false, false, unit);
}

void Direction::read(const YamlNode& n, Eigen::Vector3d& v) const {
  v = n.as_vector(3);
  if (!(v.norm() > model::kMinAxisNorm)) n.error(std::string(what) + " must not be zero");
  if (normalise) v.normalize();
}

void Reader::check_count(const YamlNode& n, std::size_t size, const Count& count) {
  const std::string why = count.why != nullptr ? std::string(" (") + count.why + ")" : "";
  if (count.min == count.max && size != count.min)
    n.error("expected " + std::to_string(count.min) + " " + count.noun + why);
  if (size > count.max)
    n.error(std::to_string(size) + " " + count.noun + "; at most " + std::to_string(count.max) +
            why);
  if (size < count.min)
    n.error(std::to_string(size) + " " + count.noun + "; at least " + std::to_string(count.min) +
            why);
}

std::string DocWriter::count_text(const Count& count) {
  const std::string noun = std::string(" ") + count.noun;
  if (count.min == count.max) return std::to_string(count.min) + noun;
  if (count.max == SIZE_MAX) return std::to_string(count.min) + " or more" + noun;
  return std::to_string(count.min) + " to " + std::to_string(count.max) + noun;
}

namespace {
// A table cell: '|' would end it.
std::string cell(const std::string& text) {
  std::string s;
  for (char c : text) s += c == '|' ? std::string("\\|") : std::string(1, c);
  return s;
}
}  // namespace

std::string key_table(const std::vector<KeyDoc>& rows) {
  std::string s = "| key | default | allowed |\n|---|---|---|\n";
  for (const KeyDoc& r : rows) {
    const std::string shown = r.default_value.empty() || r.default_value == "required"
                                  ? r.default_value
                                  : "`" + cell(r.default_value) + "`";
    s += "| `" + r.path + "` | " + shown + " | " + cell(r.allowed) + " |\n";
  }
  return s;
}

}  // namespace handsim::scenario
