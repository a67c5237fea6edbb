// libFuzzer target: `handsim compare` on bytes. The input is a --columns pattern (first
// line), then two logs separated by a line "--". Must end in a parse error, a bad-input
// error or a result: never a crash or a hang. A log compared with itself has nothing
// outside tolerance.
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "handsim/scenario/csv.h"
#include "handsim/scenario/log_compare.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace handsim::scenario;
  const std::string in(reinterpret_cast<const char*>(data), size);
  const std::size_t eol = in.find('\n');
  if (eol == std::string::npos) return 0;
  const std::size_t sep = in.find("\n--\n", eol);
  const std::string pattern = in.substr(0, eol);
  const std::string a =
      in.substr(eol + 1, sep == std::string::npos ? std::string::npos : sep - eol - 1);
  const std::string b = sep == std::string::npos ? a : in.substr(sep + 4);
  CsvTable run, golden;
  try {
    run = parse_csv(a, "run.csv");
    golden = parse_csv(b, "golden.csv");
  } catch (const std::runtime_error&) {
    return 0;
  }
  CompareOptions options;
  options.columns = pattern;
  try {
    const CompareResult r = compare_logs(run, golden, options);
    if (r.outside > r.compared || r.worst.size() != r.columns) std::abort();
  } catch (const std::invalid_argument&) {
  }
  try {
    if (compare_logs(run, run, options).outside != 0) std::abort();
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
