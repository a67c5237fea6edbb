// The scene-file tests' helpers: scenes written from the shipped box_on_table's text, and
// a check that a load fails with a given message.
#pragma once

#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>

#include "handsim/scenario/load_error.h"
#include "handsim/scenario/scene_file.h"
#include "scene_fixture.h"

namespace handsim::scenario::testing_scenes {

inline std::string slurp(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline std::string write_scene(const std::string& s) {
  const std::string path = ::testing::TempDir() + std::to_string(getpid()) + "_scene.yaml";
  std::ofstream(path) << s;
  return path;
}

// The shipped box_on_table scene, its hand written in, as text.
inline std::string inlined_scene() { return testing::scene_with_hand_inlined("box_on_table.yaml"); }

// That scene with its first `from` replaced by `to`, as a file.
inline std::string edited(const std::string& from, const std::string& to) {
  std::string s = inlined_scene();
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  s.replace(at, from.size(), to);
  return write_scene(s);
}

// The scene with `text` appended at its end (a new top-level key).
inline std::string appended(const std::string& text) { return write_scene(inlined_scene() + text); }

inline void expect_error(const std::string& path, const std::vector<std::string>& overrides,
                         const std::string& expected) {
  try {
    load_scenario(path, overrides);
    ADD_FAILURE() << "no error, expected: " << expected;
  } catch (const LoadError& e) {
    EXPECT_NE(std::string(e.what()).find(expected), std::string::npos)
        << "got: " << e.what() << "\nexpected: " << expected;
  }
}

}  // namespace handsim::scenario::testing_scenes
