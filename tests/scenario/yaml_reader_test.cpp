// The strict YAML reader (src/scenario/yaml_reader.h): positions and key paths in every
// error, YAML 1.2 numbers, unknown and duplicate keys, overrides.
#include "yaml_reader.h"

#include <string>

#include <gtest/gtest.h>

#include "error_of.h"

namespace handsim::scenario {
namespace {

using testing::error_of;

TEST(YamlReader, ErrorsNameFileLineColumnAndKeyPath) {
  const YamlNode root = YamlNode::parse("a:\n  b: [1, 2, x]\n", "f.yaml");
  EXPECT_EQ(error_of([&] { root.at("a").at("b").as_list()[2].as_double(); }),
            "f.yaml:2:13: key 'a.b[3]': expected a number, got 'x'");
  EXPECT_EQ(error_of([&] { root.at("a").at("c"); }),
            "f.yaml:2:3: key 'a': missing required key 'c'");
  EXPECT_NE(error_of([] { YamlNode::parse("a: [1,\n", "g.yaml"); }).find("g.yaml:"),
            std::string::npos);
}

TEST(YamlReader, IntegersFollowTheCoreSchema) {
  const YamlNode root =
      YamlNode::parse("dec: 010\nhex: 0x10\noct: 0o10\nneg: -7\nfrac: 1.5\nbig: 1e3\n", "f");
  EXPECT_EQ(root.at("dec").as_int(), 10);
  EXPECT_EQ(root.at("hex").as_int(), 16);
  EXPECT_EQ(root.at("oct").as_int(), 8);
  EXPECT_EQ(root.at("neg").as_int(), -7);
  EXPECT_NE(error_of([&] { root.at("frac").as_int(); }).find("expected an integer, got '1.5'"),
            std::string::npos);
  EXPECT_NE(error_of([&] { root.at("big").as_int(); }).find("expected an integer"),
            std::string::npos);
  EXPECT_EQ(root.at("hex").as_double(), 16.0);
}

TEST(YamlReader, NumbersMustBeFiniteAndInRange) {
  const YamlNode root = YamlNode::parse("n: .nan\ni: -.inf\nq: '3'\nm: 2\n", "f");
  EXPECT_NE(error_of([&] { root.at("n").as_double(); }).find("expected a finite number"),
            std::string::npos);
  EXPECT_NE(error_of([&] { root.at("i").as_double(); }).find("expected a finite number"),
            std::string::npos);
  EXPECT_NE(error_of([&] { root.at("q").as_double(); }).find("expected a number"),
            std::string::npos);  // a quoted "3" is a string
  EXPECT_NE(error_of([&] {
              root.at("m").as_in(0, 1, true, false, "kg");
            }).find("key 'm': must be in (0, 1] kg, got 2"),
            std::string::npos);
  EXPECT_EQ(root.at("m").as_in(0, 2, true, false), 2.0);
}

TEST(YamlReader, UnknownAndDuplicateKeysAreErrors) {
  const YamlNode root = YamlNode::parse("mass: 1\nmas: 2\n", "f.yaml");
  EXPECT_EQ(error_of([&] {
              root.check_keys({"mass", "size"});
            }),
            "f.yaml:2:1: key 'mas': unknown key (expected one of: mass, size)");
  const YamlNode twice = YamlNode::parse("{mass: 1, mass: 2}", "f.yaml");
  EXPECT_NE(error_of([&] { twice.check_keys({"mass"}); }).find("key 'mass': duplicate key"),
            std::string::npos);
  EXPECT_EQ(error_of([&] { root.check_keys({"mass", "mas"}); }), "");
}

TEST(YamlReader, ASecondDocumentIsAnError) {
  EXPECT_NE(error_of([] { YamlNode::parse("a: 1\n---\nb: 2\n", "f.yaml"); }).find("f.yaml:"),
            std::string::npos);
  EXPECT_EQ(error_of([] { YamlNode::parse("a: 1\n", "f.yaml"); }), "");
}

TEST(YamlReader, OverridesReplaceValuesAndNameThemselvesInErrors) {
  YamlNode root = YamlNode::parse("a:\n  b: 1\nlist: [{x: 1}, {x: 2}]\n", "f.yaml");
  root.apply_overrides({"a.b=3", "list[2].x=-1"});
  EXPECT_EQ(root.at("a").at("b").as_double(), 3.0);
  EXPECT_EQ(error_of([&] { root.at("list").as_list()[1].at("x").as_positive(); }),
            "--set list[2].x: key 'list[2].x': must be positive, got -1");
  YamlNode bad = YamlNode::parse("list: [1]\n", "f.yaml");
  EXPECT_NE(error_of([&] { bad.apply_overrides({"list[0]=1"}); }).find("count from 1"),
            std::string::npos);
}

TEST(YamlReader, MessagesCutLongValues) {
  const std::string long_value(1000, 'x');
  const std::string cut = cut_for_message(long_value);
  EXPECT_LT(cut.size(), 100u);
  EXPECT_NE(cut.find("(1000 characters)"), std::string::npos);
  EXPECT_EQ(format_number(1e300), "1e+300");
  EXPECT_EQ(cut_for_message("short"), "short");
}

}  // namespace
}  // namespace handsim::scenario
