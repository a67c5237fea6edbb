// Reading the CSV logs that runs write (plain comma-separated cells, no quoting: the
// runner never writes a comma inside a cell).
#pragma once

#include <string>
#include <vector>

namespace handsim::scenario {

struct CsvTable {
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;  // each as long as `columns`
  int column(const std::string& name) const;   // -1 if absent
};

// At most this many bytes of a log are read (a run's log is about 1 kB per period).
inline constexpr std::size_t kMaxCsvBytes = 256u << 20;

std::vector<std::string> split_csv_line(const std::string& line);

// Lines end in LF or CRLF. Throws std::runtime_error if the text is empty or a row's
// length differs from the header's (naming `name`:line).
CsvTable parse_csv(const std::string& text, const std::string& name);
// The same from a file; also throws if it cannot be read or is larger than kMaxCsvBytes.
CsvTable read_csv(const std::string& path);

}  // namespace handsim::scenario
