#include "handsim/scenario/grasp_file.h"

#include <algorithm>
#include <string>

#include <gtest/gtest.h>

#include "handsim/scenario/load_error.h"

namespace handsim::scenario {
namespace {

const char* kValid = R"(model: point
mass: 1.0
wrench: [0, 0, 9.81, 0, 2, 0]
friction: 0.6
contacts:
  - {position: [-0.5, -0.5, -1], normal: [0, 0, 2]}
  - {position: [0, -1, -0.5], normal: [0, 1, 0], friction: 0.8}
  - {position: [1, -0.5, 0], normal: [-1, 0, 0]}
solver: {alpha: 0.95, dead_band: 0.5, max_iterations: 77}
)";

TEST(GraspFile, ReadsEveryFieldWithDefaultsAndOverrides) {
  const GraspFile g = parse_grasp_file(kValid, "g.yaml");
  EXPECT_EQ(g.model, gfo::ContactModel::kPoint);
  EXPECT_EQ(g.mass, 1.0);
  EXPECT_EQ(g.solver.gravity, 9.81);
  EXPECT_EQ(g.wrench(4), 2.0);
  ASSERT_EQ(g.contacts.size(), 3u);
  EXPECT_EQ(g.contacts[0].mu, 0.6);
  EXPECT_EQ(g.contacts[1].mu, 0.8);
  EXPECT_EQ(g.contacts[0].n_W.z(), 2.0);  // normalised by the solver, not the loader
  EXPECT_EQ(g.solver.alpha, 0.95);
  EXPECT_EQ(g.solver.dead_band, 0.5);
  EXPECT_EQ(g.solver.max_iterations, 77);
}

// Replaces the first occurrence of `from` in the valid file.
std::string edit(const std::string& from, const std::string& to) {
  std::string s = kValid;
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

void expect_error(const std::string& text, const std::string& expected) {
  try {
    parse_grasp_file(text, "g.yaml");
    ADD_FAILURE() << "no error, expected: " << expected;
  } catch (const LoadError& e) {
    EXPECT_NE(std::string(e.what()).find(expected), std::string::npos)
        << "got: " << e.what() << "\nexpected: " << expected;
  }
}

TEST(GraspFile, ErrorsNameFileLineColumnAndKey) {
  expect_error("", "g.yaml:1:1: the document is empty");
  expect_error("model: [point\n", "g.yaml:");  // syntax error with a position
  expect_error(edit("mass: 1.0", "mas: 1.0"), "g.yaml:2:1: key 'mas': unknown key");
  expect_error(edit("mass: 1.0", "mass: heavy"),
               "g.yaml:2:7: key 'mass': expected a number, got 'heavy'");
  expect_error(edit("mass: 1.0", "mass: -1"), "g.yaml:2:7: key 'mass': must be positive");
  expect_error(edit("mass: 1.0", "mass: .nan"), "key 'mass': expected a finite number");
  expect_error(edit("mass: 1.0\n", ""), "g.yaml:1:1: missing required key 'mass'");
  expect_error(edit("model: point", "model: rigid"), "key 'model': expected one of point, soft");
  expect_error(edit("[0, 0, 9.81, 0, 2, 0]", "[0, 0, 9.81]"),
               "g.yaml:3:9: key 'wrench': expected a list of 6 numbers");
  expect_error(edit("normal: [0, 0, 2]", "normal: [0, 0, 0]"),
               "g.yaml:6:42: key 'contacts[1].normal': normal must not be zero");
  expect_error(edit("normal: [0, 1, 0]", "normal: [0, x, 0]"),
               "key 'contacts[2].normal[2]': expected a number, got 'x'");
  expect_error(edit("friction: 0.8}", "friction: 0.8, color: red}"),
               "g.yaml:7:65: key 'contacts[2].color': unknown key");
  expect_error(edit("friction: 0.8}", "friction: 0}"),
               "key 'contacts[2].friction': must be positive");
  expect_error(edit("friction: 0.6\n", ""), "key 'contacts[1]': no friction");
  expect_error(edit("alpha: 0.95", "alpha: 1"), "key 'solver.alpha': must be in (0, 1)");
  expect_error(edit("dead_band: 0.5", "dead_band: 0"), "key 'solver.dead_band': must be in (0, 1]");
  expect_error(edit("max_iterations: 77", "max_iterations: 7.5"),
               "key 'solver.max_iterations': expected an integer");
  expect_error(edit("max_iterations: 77", "max_iterations: 0"),
               "key 'solver.max_iterations': must be in [1, 10000]");
  expect_error(edit("mass: 1.0", "mass: 1.0\nmass: 2.0"), "g.yaml:3:1: key 'mass': duplicate key");
  expect_error(edit("  - {position: [1, -0.5, 0], normal: [-1, 0, 0]}\n", ""),
               "key 'contacts': 2 contact(s): the point model needs at least 3");
  expect_error("- 1\n- 2\n", "g.yaml:1:1: expected a mapping");
  expect_error(edit("model: point", "model: soft"), "no torsional_friction for a soft contact");
}

TEST(GraspFile, MissingFileIsALoadError) {
  EXPECT_THROW(load_grasp_file("/nonexistent/grasp.yaml"), LoadError);
}

// YAML 1.2 core schema: a leading zero is decimal, 0o and 0x are octal and hex (YAML 1.1,
// and yaml-cpp's own reading, took 010 as 8); a quoted scalar is a string.
TEST(GraspFile, IntegersAndNumbersFollowTheYaml12CoreSchema) {
  EXPECT_EQ(parse_grasp_file(edit("max_iterations: 77", "max_iterations: 010"), "g.yaml")
                .solver.max_iterations,
            10);
  EXPECT_EQ(parse_grasp_file(edit("max_iterations: 77", "max_iterations: 0x10"), "g.yaml")
                .solver.max_iterations,
            16);
  EXPECT_EQ(parse_grasp_file(edit("max_iterations: 77", "max_iterations: 0o10"), "g.yaml")
                .solver.max_iterations,
            8);
  EXPECT_EQ(parse_grasp_file(edit("max_iterations: 77", "max_iterations: +12"), "g.yaml")
                .solver.max_iterations,
            12);
  EXPECT_EQ(parse_grasp_file(edit("mass: 1.0", "mass: 0x1"), "g.yaml").mass, 1.0);
  EXPECT_EQ(parse_grasp_file(edit("mass: 1.0", "mass: 012"), "g.yaml").mass, 12.0);
  EXPECT_EQ(parse_grasp_file(edit("mass: 1.0", "mass: .5e1"), "g.yaml").mass, 5.0);
  EXPECT_EQ(parse_grasp_file(edit("mass: 1.0", "mass: 2."), "g.yaml").mass, 2.0);
  for (const char* bad : {"mass: \"1.0\"", "mass: '1.0'", "mass: 1_000", "mass: 0b1", "mass: 1e",
                          "mass: .", "mass: 0x", "mass: 1.0.0", "mass: ' 1'", "mass: 1e999"}) {
    SCOPED_TRACE(bad);
    EXPECT_THROW(parse_grasp_file(edit("mass: 1.0", bad), "g.yaml"), LoadError);
  }
  for (const char* bad : {"max_iterations: 1.0", "max_iterations: 0x", "max_iterations: 0o9",
                          "max_iterations: 99999999999999999999", "max_iterations: \"10\""}) {
    SCOPED_TRACE(bad);
    EXPECT_THROW(parse_grasp_file(edit("max_iterations: 77", bad), "g.yaml"), LoadError);
  }
}

TEST(GraspFile, CrOnlyAndCrlfLineEndingsReadAsLf) {
  std::string cr = kValid, crlf;
  std::replace(cr.begin(), cr.end(), '\n', '\r');
  for (char c : std::string(kValid)) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  for (const std::string& text : {cr, crlf}) {
    const GraspFile g = parse_grasp_file(text, "g.yaml");
    EXPECT_EQ(g.contacts.size(), 3u);
    EXPECT_EQ(g.solver.max_iterations, 77);
  }
  std::replace(cr.begin(), cr.end(), '7', 'x');
  try {
    parse_grasp_file(cr, "g.yaml");
    FAIL() << "loaded";
  } catch (const LoadError& e) {
    EXPECT_NE(std::string(e.what()).find("g.yaml:9:55: key 'solver.max_iterations'"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace handsim::scenario
