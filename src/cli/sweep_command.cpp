// `handsim sweep`: hands its arguments to the Python package's sweep (handsim.sweep), run
// by the interpreter the package was built for. The process is replaced (execv): no
// shell, and the arguments reach Python as they are.
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <ostream>
#include <string>
#include <system_error>
#include <vector>

#include "commands.h"

namespace handsim::cli {
namespace {

namespace fs = std::filesystem;

// Where the package is: the install tree beside the running executable
// (HANDSIM_PYTHON_RELATIVE, from the binary directory to the site directory), else the
// build tree's (HANDSIM_PYTHON_BUILD).
std::vector<fs::path> package_candidates(const fs::path& exe) {
  return {exe.parent_path() / HANDSIM_PYTHON_RELATIVE, fs::path(HANDSIM_PYTHON_BUILD)};
}

}  // namespace

int sweep_command(int argc, const char* const* argv, std::ostream& err) {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) {
    err << "handsim sweep: cannot find the running executable: " << ec.message() << "\n";
    return kExitInternal;
  }
  std::string site, tried;
  for (const fs::path& p : package_candidates(exe)) {
    if (fs::exists(p / "handsim" / "sweep.py", ec)) {
      site = fs::weakly_canonical(p, ec).string();
      break;
    }
    tried += "\n  " + p.string();
  }
  if (site.empty()) {
    err << "handsim sweep: the Python package is not installed (looked in:" << tried
        << ")\n(build with -DHANDSIM_PYTHON=ON)\n";
    return kExitBadInput;
  }
  const char* old = std::getenv("PYTHONPATH");
  const std::string path = site + (old != nullptr && *old != '\0' ? ":" + std::string(old) : "");
  if (setenv("PYTHONPATH", path.c_str(), 1) != 0 || setenv("HANDSIM_EXE", exe.c_str(), 1) != 0) {
    err << "handsim sweep: cannot set the environment: " << std::strerror(errno) << "\n";
    return kExitResource;
  }
  std::vector<const char*> args = {HANDSIM_PYTHON_EXECUTABLE, "-m", "handsim.sweep"};
  for (int i = 0; i < argc; ++i) args.push_back(argv[i]);
  args.push_back(nullptr);
  execv(HANDSIM_PYTHON_EXECUTABLE, const_cast<char* const*>(args.data()));
  err << "handsim sweep: cannot run " << HANDSIM_PYTHON_EXECUTABLE << ": " << std::strerror(errno)
      << "\n";
  return kExitBadInput;
}

}  // namespace handsim::cli
