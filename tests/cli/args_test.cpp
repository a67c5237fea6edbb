// The command-line reader: values by name in both spellings, repeats, flags, numbers
// that must parse completely, and what is left over.
#include "args.h"

#include <gtest/gtest.h>

namespace handsim::cli {
namespace {

Args make(std::vector<const char*> argv) {
  return Args(static_cast<int>(argv.size()), argv.data());
}

TEST(Args, ValuesInBothSpellingsTheLastWins) {
  Args a = make({"--alpha", "0.9", "file.yaml", "--alpha=0.5"});
  EXPECT_EQ(a.value("--alpha"), "0.5");
  EXPECT_EQ(a.positional(1, 1), std::vector<std::string>{"file.yaml"});
}

TEST(Args, RepeatedValuesKeepTheirOrder) {
  Args a = make({"--set", "a=1", "--set=b=2", "--set", "c=3"});
  EXPECT_EQ(a.values("--set"), (std::vector<std::string>{"a=1", "b=2", "c=3"}));
  EXPECT_TRUE(a.positional(0, 0).empty());
}

TEST(Args, FlagsAndAbsentOptions) {
  Args a = make({"--json", "x"});
  EXPECT_TRUE(a.flag("--json"));
  EXPECT_FALSE(a.flag("--quiet"));
  EXPECT_FALSE(a.value("--alpha").has_value());
  EXPECT_FALSE(a.number("--alpha").has_value());
}

TEST(Args, NumbersMustParseCompletelyAndBeFinite) {
  EXPECT_EQ(make({"--a", "1e-3"}).number("--a"), 1e-3);
  for (const char* bad : {"1x", "", "nan", "inf", "0x", "--"}) {
    Args a = make({"--a", bad});
    EXPECT_THROW(a.number("--a"), UsageError) << bad;
  }
  EXPECT_EQ(make({"--n", "32"}).integer("--n", 1), 32);
  EXPECT_THROW(make({"--n", "0"}).integer("--n", 1), UsageError);
  EXPECT_THROW(make({"--n", "2.5"}).integer("--n", 1), UsageError);
}

TEST(Args, MissingValuesUnknownOptionsAndCountsAreUsageErrors) {
  EXPECT_THROW(make({"--alpha"}).value("--alpha"), UsageError);
  EXPECT_THROW(make({"--bogus", "f"}).positional(1, 1), UsageError);
  EXPECT_THROW(make({}).positional(1, 1), UsageError);
  EXPECT_THROW(make({"a", "b"}).positional(1, 1), UsageError);
}

}  // namespace
}  // namespace handsim::cli
