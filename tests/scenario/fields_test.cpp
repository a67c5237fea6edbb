// The field lists' archives (src/scenario/fields.h) on a small struct: one list reads,
// checks, writes and documents it, and what is written reads back the same.
#include "fields.h"

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "error_of.h"

namespace handsim::scenario {
namespace {

enum class Shape { kBox, kBall };
constexpr std::array<const char*, 2> kShapeNames = {"box", "ball"};

struct Part {
  std::string name;
  double mass = 1;
  int count = 2;
  Shape shape = Shape::kBox;
  Eigen::Vector3d size = Eigen::Vector3d(1, 2, 3);
  std::vector<double> times;
  int finger = -1;  // 0-based; -1 none, then left out
};

struct OneBased {
  void read(const YamlNode& n, int& v) const { v = n.as_int() - 1; }
  void write(YAML::Emitter& out, int v) const { out << v + 1; }
  bool omit(int v) const { return v < 0; }
  std::string describe() const { return "from 1"; }
};

template <typename A>
void fields(A& a, Part& p) {
  a.field("name", p.name, Text{}, Presence::kRequired);
  a.field("mass", p.mass, Number{.lo = 0, .hi = 10, .lo_open = true, .unit = "kg"});
  a.field("count", p.count, Integer{.lo = 1, .hi = 5});
  a.field("shape", p.shape, choice<Shape>(kShapeNames));
  a.field("size", p.size, Extent{.lo = 0.5, .hi = 5, .unit = "m"});
  a.check("size", [&]() -> std::string {
    return p.shape == Shape::kBall && p.size.x() != p.size.y() ? "a ball is round" : "";
  });
  a.list("times", p.times, Count{0, 2, "times"},
         [](auto& item, double& t) { item.value(t, Number{.lo = 0, .hi = 1}); });
  a.field("finger", p.finger, OneBased{});
  double alias = 0;
  a.field("alias", alias, Number{}, Presence::kInputOnly);
}

Part read(const std::string& text) {
  Part p;
  Reader::map(YamlNode::parse(text, "p.yaml"), [&](auto& a) { fields(a, p); });
  return p;
}

std::string write(Part p) {
  YAML::Emitter out;
  {
    Writer w(out);
    fields(w, p);
  }
  return out.c_str();
}

using testing::error_of;

TEST(Fields, ReadsEveryFieldAndKeepsDefaults) {
  const Part p = read("{name: a, count: 3, shape: ball, size: [1, 1, 2], times: [0.5], finger: 2}");
  EXPECT_EQ(p.name, "a");
  EXPECT_EQ(p.mass, 1);
  EXPECT_EQ(p.count, 3);
  EXPECT_EQ(p.shape, Shape::kBall);
  EXPECT_EQ(p.size, Eigen::Vector3d(1, 1, 2));
  EXPECT_EQ(p.times, std::vector<double>{0.5});
  EXPECT_EQ(p.finger, 1);
}

TEST(Fields, WrittenFormReadsBackTheSame) {
  const Part p = read("{name: a, mass: 0.25, shape: ball, size: [1, 1, 2], times: [0.1, 0.7]}");
  const std::string text = write(p);
  EXPECT_EQ(text.find("finger"), std::string::npos) << text;  // omitted: none
  EXPECT_EQ(text.find("alias"), std::string::npos) << text;   // input only
  EXPECT_EQ(write(read(text)), text);
  EXPECT_NE(text.find("times: [0.1, 0.7]"), std::string::npos) << text;
}

TEST(Fields, ErrorsNameTheKey) {
  EXPECT_NE(error_of([] { read("{mass: 1}"); }).find("missing required key 'name'"),
            std::string::npos);
  EXPECT_NE(error_of([] { read("{name: a, mas: 1}"); })
                .find("key 'mas': unknown key (expected one of: name, mass, count, shape, size, "
                      "times, finger, alias)"),
            std::string::npos);
  EXPECT_NE(error_of([] { read("{name: a, mass: 0}"); }).find("key 'mass': must be in (0, 10] kg"),
            std::string::npos);
  EXPECT_NE(error_of([] { read("{name: a, count: 6}"); }).find("key 'count': must be in [1, 5]"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              read("{name: a, shape: cone}");
            }).find("key 'shape': expected one of box, ball, got 'cone'"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              read("{name: a, size: [1, 9, 1]}");
            }).find("key 'size': every component must be in [0.5, 5] m"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              read("{name: a, times: [0, 0.5, 1]}");
            }).find("key 'times': 3 times; at most 2"),
            std::string::npos);
  EXPECT_NE(error_of([] { read("{name: a, times: [2]}"); }).find("key 'times[1]': must be in"),
            std::string::npos);
}

TEST(Fields, ChecksRunAfterTheFieldsTheyFollow) {
  EXPECT_NE(error_of([] {
              read("{name: a, shape: ball, size: [1, 2, 2]}");
            }).find("p.yaml:1:30: key 'size': a ball is round"),
            std::string::npos);
  // Without the key, the check reports at the mapping.
  EXPECT_NE(error_of([] { read("{name: a, shape: ball}"); }).find("a ball is round"),
            std::string::npos);
  EXPECT_EQ(error_of([] { read("{name: a, shape: box, size: [1, 2, 2]}"); }), "");
}

TEST(Fields, DocumentsEveryKeyWithItsDefault) {
  Part p;
  std::vector<KeyDoc> rows;
  DocWriter doc(rows, "part.");
  fields(doc, p);
  const std::string table = key_table(rows);
  EXPECT_NE(table.find("| `part.name` | required | text |"), std::string::npos) << table;
  EXPECT_NE(table.find("| `part.mass` | `1` | (0, 10] kg |"), std::string::npos) << table;
  EXPECT_NE(table.find("| `part.shape` | `box` | box \\| ball |"), std::string::npos) << table;
  EXPECT_NE(table.find("| `part.times` |  | a list of 0 to 2 times, each [0, 1] |"),
            std::string::npos)
      << table;
  EXPECT_NE(table.find("| `part.finger` |  | from 1 |"), std::string::npos) << table;
  EXPECT_NE(table.find("| `part.alias` |  |"), std::string::npos) << table;
}

}  // namespace
}  // namespace handsim::scenario
