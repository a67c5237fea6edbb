// Runs the handsim executable from the source tree and captures its exit code and output.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

namespace handsim::testing {

struct CliRun {
  int exit_code = -1;
  std::string out, err;
};

inline std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A path under the test temporary directory, unique to this process, with nothing there.
inline std::filesystem::path fresh_path(const std::string& name) {
  const std::filesystem::path d =
      std::filesystem::path(::testing::TempDir()) / (std::to_string(getpid()) + "_" + name);
  std::filesystem::remove_all(d);
  return d;
}

// `s` as one word for the shell, whatever it holds.
inline std::string shell_quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// Runs `cmd` with /bin/sh in the source directory and captures its output.
inline CliRun run_command(const std::string& cmd) {
  // CTest runs test processes in parallel: one capture file per process and call.
  static int calls = 0;
  const std::string tmp = ::testing::TempDir() + "handsim_cli_" + std::to_string(getpid()) + "_" +
                          std::to_string(++calls);
  const std::string full = std::string("cd '") + HANDSIM_SOURCE_DIR + "' && " + cmd + " >'" + tmp +
                           ".out' 2>'" + tmp + ".err'";
  const int status = std::system(full.c_str());
  CliRun r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(tmp + ".out");
  r.err = slurp(tmp + ".err");
  std::filesystem::remove(tmp + ".out");
  std::filesystem::remove(tmp + ".err");
  return r;
}

// `args` is shell-quoted by the caller as needed; `env` (e.g. "PATH=/x") is put before
// the executable.
inline CliRun handsim(const std::string& args, const std::string& env = "") {
  return run_command(env + " '" + HANDSIM_EXE + "' " + args);
}

}  // namespace handsim::testing
