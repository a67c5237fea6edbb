// The CSV reader of logs: cells, line ends, ragged rows and empty input.
#include "handsim/scenario/csv.h"

#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

namespace handsim::scenario {
namespace {

TEST(Csv, SplitsEveryCellIncludingEmptyOnes) {
  EXPECT_EQ(split_csv_line("a,b,c"), (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(split_csv_line(",x,"), (std::vector<std::string>{"", "x", ""}));
  EXPECT_EQ(split_csv_line(""), (std::vector<std::string>{""}));
}

TEST(Csv, ReadsAHeaderAndRowsWithLfOrCrlf) {
  for (const char* text :
       {"t,x\n0.01,1\n0.02,2\n", "t,x\r\n0.01,1\r\n0.02,2\r\n", "t,x\n0.01,1\n0.02,2"}) {
    const CsvTable t = parse_csv(text, "log.csv");
    EXPECT_EQ(t.columns, (std::vector<std::string>{"t", "x"})) << text;
    ASSERT_EQ(t.rows.size(), 2u) << text;
    EXPECT_EQ(t.rows[1], (std::vector<std::string>{"0.02", "2"})) << text;
    EXPECT_EQ(t.column("x"), 1);
    EXPECT_EQ(t.column("y"), -1);
  }
}

TEST(Csv, ARaggedRowNamesItsLine) {
  try {
    parse_csv("t,x\n0.01,1\n0.02\n", "log.csv");
    FAIL() << "a short row was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "log.csv:3: 1 cells, the header has 2");
  }
  EXPECT_THROW(parse_csv("t,x\n0.01,1,2\n", "log.csv"), std::runtime_error);
}

TEST(Csv, EmptyInputAndMissingFilesAreErrors) {
  EXPECT_THROW(parse_csv("", "log.csv"), std::runtime_error);
  EXPECT_THROW(read_csv("/nonexistent/log.csv"), std::runtime_error);
  EXPECT_THROW(read_csv("/"), std::runtime_error);  // a directory
}

}  // namespace
}  // namespace handsim::scenario
