// Reading the CSV logs that runs write (plain comma-separated cells, no quoting: the
// runner never writes a comma inside a cell).
#pragma once

#include <string>
#include <vector>

namespace handsim::scenario {

struct CsvTable {
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;  // each as long as `columns`
  int column(const std::string& name) const;  // -1 if absent
};

std::vector<std::string> split_csv_line(const std::string& line);

// Throws std::runtime_error if the file cannot be read, is empty, or a row's length
// differs from the header's (naming file:line).
CsvTable read_csv(const std::string& path);

}  // namespace handsim::scenario
