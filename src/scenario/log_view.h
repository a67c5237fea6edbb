// A LogTable's columns by name: the log of a run in memory, or log.csv read back.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "handsim/scenario/runner.h"

namespace handsim::scenario {

struct LogView {
  const LogTable& table;

  int index(const std::string& name) const {
    const auto it = std::find(table.columns.begin(), table.columns.end(), name);
    return it == table.columns.end() ? -1 : static_cast<int>(it - table.columns.begin());
  }
  // Throws std::invalid_argument when the log has no such column.
  void require(const std::string& name) const {
    if (index(name) < 0) throw std::invalid_argument("the log has no column '" + name + "'");
  }
  // Numbers; NaN for a blank cell, and all NaN for an absent column or one of words.
  std::vector<double> column(const std::string& name) const {
    std::vector<double> v(static_cast<std::size_t>(table.rows),
                          std::numeric_limits<double>::quiet_NaN());
    const int c = index(name);
    if (c >= 0 && !table.text[static_cast<std::size_t>(c)])
      for (long r = 0; r < table.rows; ++r)
        v[static_cast<std::size_t>(r)] = table.at(r, static_cast<std::size_t>(c));
    return v;
  }
  // Words; "" for a blank cell, and all "" for an absent column. A column read back from
  // log.csv with only blank cells is not one of words, and gives "" too.
  std::vector<std::string> words(const std::string& name) const {
    std::vector<std::string> v(static_cast<std::size_t>(table.rows));
    const int c = index(name);
    if (c >= 0 && table.text[static_cast<std::size_t>(c)])
      for (long r = 0; r < table.rows; ++r) {
        const double w = table.at(r, static_cast<std::size_t>(c));
        if (!std::isnan(w))
          v[static_cast<std::size_t>(r)] = table.words[static_cast<std::size_t>(w)];
      }
    return v;
  }
};

}  // namespace handsim::scenario
