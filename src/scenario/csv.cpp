#include "handsim/scenario/csv.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "bounded_read.h"

namespace handsim::scenario {

int CsvTable::column(const std::string& name) const {
  const auto it = std::find(columns.begin(), columns.end(), name);
  return it == columns.end() ? -1 : static_cast<int>(it - columns.begin());
}

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> cells;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    cells.push_back(
        line.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return cells;
}

CsvTable parse_csv(const std::string& text, const std::string& name) {
  CsvTable t;
  std::size_t pos = 0;
  long n = 0;
  bool header = true;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(pos, end - pos);
    pos = end + 1;
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();  // CRLF
    if (header) {
      t.columns = split_csv_line(line);
      header = false;
      continue;
    }
    auto cells = split_csv_line(line);
    if (cells.size() != t.columns.size())
      throw std::runtime_error(name + ":" + std::to_string(n) + ": " +
                               std::to_string(cells.size()) + " cells, the header has " +
                               std::to_string(t.columns.size()));
    t.rows.push_back(std::move(cells));
  }
  if (header) throw std::runtime_error(name + ": empty file");
  return t;
}

CsvTable read_csv(const std::string& path) {
  return parse_csv(read_bounded(path, kMaxCsvBytes), path);
}

}  // namespace handsim::scenario
