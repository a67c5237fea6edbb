#include "handsim/scenario/run_dir.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>
#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string_view>
#include <vector>

namespace handsim::scenario {
namespace fs = std::filesystem;
namespace {

// Every name a run writes at the top of its directory, temporaries included.
constexpr std::array<std::string_view, 16> kRunFiles = {
    RunDirectory::kMarker, "log.csv",         "log.csv.partial",   "summary.json",
    "summary.json.tmp",    "scenario.yaml",   "scenario.yaml.tmp", "snapshots.png",
    "snapshots.png.tmp",   "run.mp4",         "run.tmp.mp4",       "ffmpeg.log",
    "report.html",         "report.html.tmp", "replay.json",       "replay.json.tmp"};
constexpr const char* kFrames = "frames";
constexpr const char* kPlots = "plots";  // tools/plot_run.py's, part of the run it plots

bool is_run_file(const std::string& name) {
  return std::find(kRunFiles.begin(), kRunFiles.end(), name) != kRunFiles.end();
}

// frame_NNNNN.png, or its temporary.
bool is_frame_file(const std::string& name) {
  std::string_view n = name;
  if (n.size() > 4 && n.substr(n.size() - 4) == ".tmp") n.remove_suffix(4);
  if (n.size() < 15 || n.substr(0, 6) != "frame_" || n.substr(n.size() - 4) != ".png") return false;
  const std::string_view digits = n.substr(6, n.size() - 10);
  return std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// What tools/plot_run.py writes: forces_finger<k>.png, iterations.png, pose.png, and
// their temporaries (NAME.tmp.png).
bool is_plot_file(const std::string& name) {
  std::string_view n = name;
  if (n.size() < 4 || n.substr(n.size() - 4) != ".png") return false;
  n.remove_suffix(4);
  if (n.size() > 4 && n.substr(n.size() - 4) == ".tmp") n.remove_suffix(4);
  if (n == "iterations" || n == "pose") return true;
  if (n.substr(0, 13) != "forces_finger" || n.size() == 13) return false;
  const std::string_view digits = n.substr(13);
  return std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; });
}

bool is_regular(const fs::directory_entry& e) {
  std::error_code ec;
  return e.symlink_status(ec).type() == fs::file_type::regular;
}
bool is_plain_dir(const fs::directory_entry& e) {
  std::error_code ec;
  return e.symlink_status(ec).type() == fs::file_type::directory;
}

std::string reason(int err) { return std::strerror(err); }

[[noreturn]] void fail(const fs::path& where, const std::string& what) {
  throw OutputError(where.string() + ": " + what);
}

std::string pid_in(int fd) {
  char buf[32] = {};
  const ssize_t n = pread(fd, buf, sizeof buf - 1, 0);
  std::string s(buf, n > 0 ? static_cast<std::size_t>(n) : 0);
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s.empty() ? "unknown" : s;
}

}  // namespace

std::vector<std::string> foreign_entries(const fs::path& dir, std::size_t max) {
  std::vector<std::string> out;
  std::error_code ec;
  const bool marked =
      fs::symlink_status(dir / RunDirectory::kMarker, ec).type() == fs::file_type::regular;
  auto add = [&](const std::string& name) {
    if (out.size() < max) out.push_back(name);
  };
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (marked && is_run_file(name) && is_regular(e)) continue;
    if (marked && name == kFrames && is_plain_dir(e)) {
      std::error_code ec2;
      for (const auto& cam : fs::directory_iterator(e.path(), ec2)) {
        const std::string cam_name = std::string(kFrames) + "/" + cam.path().filename().string();
        if (!is_plain_dir(cam)) {
          add(cam_name);
          continue;
        }
        std::error_code ec3;
        for (const auto& f : fs::directory_iterator(cam.path(), ec3))
          if (!is_regular(f) || !is_frame_file(f.path().filename().string()))
            add(cam_name + "/" + f.path().filename().string());
        if (ec3) add(cam_name + " (unreadable)");
      }
      if (ec2) add(std::string(kFrames) + " (unreadable)");
      continue;
    }
    if (marked && name == kPlots && is_plain_dir(e)) {
      std::error_code ec2;
      for (const auto& f : fs::directory_iterator(e.path(), ec2))
        if (!is_regular(f) || !is_plot_file(f.path().filename().string()))
          add(std::string(kPlots) + "/" + f.path().filename().string());
      if (ec2) add(std::string(kPlots) + " (unreadable)");
      continue;
    }
    add(name);
  }
  if (ec) add("(unreadable: " + ec.message() + ")");
  return out;
}

void write_atomically(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr) throw WriteError(tmp.string() + ": cannot write: " + std::strerror(errno));
  const bool written = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  const int err = errno;
  if (std::fclose(f) != 0 || !written)
    throw WriteError(tmp.string() + ": cannot write: " + std::strerror(written ? errno : err));
  fs::rename(tmp, path);
}

bool remove_run_files(const fs::path& dir) {
  std::error_code ec;
  if (!foreign_entries(dir, 1).empty()) return false;
  if (fs::symlink_status(dir / RunDirectory::kMarker, ec).type() == fs::file_type::regular) {
    for (const auto& cam : fs::directory_iterator(dir / kFrames, ec)) {
      std::error_code ec2;
      for (const auto& f : fs::directory_iterator(cam.path(), ec2)) fs::remove(f.path(), ec2);
      fs::remove(cam.path(), ec2);
    }
    fs::remove(dir / kFrames, ec);
    for (const auto& f : fs::directory_iterator(dir / kPlots, ec)) {
      std::error_code ec2;
      fs::remove(f.path(), ec2);
    }
    fs::remove(dir / kPlots, ec);
    for (std::string_view name : kRunFiles)
      if (name != RunDirectory::kMarker) fs::remove(dir / std::string(name), ec);
    fs::remove(dir / RunDirectory::kMarker, ec);  // last: until here the directory is ours
  }
  fs::remove(dir, ec);  // only if empty
  return !fs::exists(fs::symlink_status(dir, ec));
}

fs::path resolve_run_path(const fs::path& requested) {
  std::error_code ec;
  fs::path target = fs::absolute(requested, ec).lexically_normal();
  if (ec) fail(requested, "cannot resolve the path: " + ec.message());
  if (!target.has_filename()) target = target.parent_path();  // a trailing '/'
  const fs::file_status st = fs::symlink_status(target, ec);
  if (fs::is_symlink(st)) {
    const fs::path to = fs::read_symlink(target, ec);
    if (!fs::exists(fs::status(target, ec)))
      fail(requested, "is a dangling symbolic link (to " + to.string() + ")");
    target = fs::canonical(target, ec);
    if (ec) fail(requested, "cannot resolve the symbolic link: " + ec.message());
  }
  if (target == target.root_path()) fail(requested, "is the root directory");
  if (fs::exists(fs::symlink_status(target, ec)) && !fs::is_directory(fs::status(target, ec)))
    fail(requested, "exists and is not a directory");
  return target;
}

RunLock::RunLock(const fs::path& dir, const fs::path& shown, const std::string& otherwise)
    : path_(dir.parent_path() / ("." + dir.filename().string() + ".handsim-lock")) {
  // The lock file is unlinked by its holder when it is done; a process that opened the
  // old file before the unlink must not think it holds the lock, so it checks that its
  // file is still the one at the path.
  for (int attempt = 0; fd_ < 0; ++attempt) {
    const int fd = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) fail(shown, "cannot create the lock " + path_.string() + ": " + reason(errno));
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      const std::string pid = pid_in(fd);
      ::close(fd);
      if (err == EWOULDBLOCK)
        fail(shown, "another handsim process (pid " + pid + ") is writing here; wait for it" +
                        (otherwise.empty() ? "" : " or " + otherwise));
      fail(shown, "cannot lock " + path_.string() + ": " + reason(err));
    }
    struct stat held {
    }, now{};
    if (::fstat(fd, &held) == 0 && ::stat(path_.c_str(), &now) == 0 && held.st_ino == now.st_ino &&
        held.st_dev == now.st_dev) {
      fd_ = fd;
    } else {
      ::close(fd);
      if (attempt > 100) fail(shown, "cannot take the lock " + path_.string());
    }
  }
  // The pid is only for another process's message: the lock holds whether or not it is
  // written.
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd_, 0) == 0) static_cast<void>(::pwrite(fd_, pid.data(), pid.size(), 0));
}

RunLock::~RunLock() {
  ::unlink(path_.c_str());  // while still holding it: see the constructor
  ::close(fd_);
}

RunDirectory::RunDirectory(const fs::path& requested, bool force) {
  const fs::path shown = requested;
  std::error_code ec;
  target_ = resolve_run_path(requested);
  const fs::path parent = target_.parent_path();
  const std::string name = target_.filename().string();
  fs::create_directories(parent, ec);
  if (ec) fail(parent, "cannot create directory: " + ec.message());
  staging_ = parent / ("." + name + ".handsim-staging");
  lock_.emplace(target_, shown, "choose another --out");

  if (fs::exists(fs::symlink_status(target_, ec))) {
    const auto foreign = foreign_entries(target_);
    if (!foreign.empty()) {
      std::string list;
      for (const auto& f : foreign) list += (list.empty() ? "" : ", ") + f;
      fail(shown, "holds files that handsim did not write (" + list +
                      "); move them or choose another --out");
    }
    if (!fs::is_empty(target_, ec) && !force)
      fail(shown, "holds a previous run (use --force to replace it)");
  }
  if (fs::exists(fs::symlink_status(staging_, ec)) && !remove_run_files(staging_))
    fail(staging_, "left by an earlier run, holds files that handsim did not write; move them");
  if (!fs::create_directory(staging_, ec) || ec)
    fail(staging_, "cannot create directory: " + (ec ? ec.message() : std::string("it exists")));
  std::FILE* f = std::fopen((staging_ / kMarker).c_str(), "wb");
  if (f == nullptr) fail(staging_ / kMarker, "cannot write: " + reason(errno));
  std::fputs("written by handsim run; handsim run --force replaces this directory as a whole\n", f);
  if (std::fclose(f) != 0) fail(staging_ / kMarker, "cannot write: " + reason(errno));
}

void RunDirectory::commit() {
  std::error_code ec;
  if (fs::exists(fs::symlink_status(target_, ec)) && !fs::is_empty(target_, ec)) {
    // Checked again: files may have appeared in DIR while the run was going.
    const auto foreign = foreign_entries(target_, 1);
    if (!foreign.empty()) {
      keep_ = true;
      fail(target_, "'" + foreign.front() + "' appeared there during the run; the run is kept in " +
                        staging_.string());
    }
    if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, target_.c_str(), RENAME_EXCHANGE) != 0) {
      const int err = errno;
      if (err != EINVAL && err != ENOSYS) {
        keep_ = true;
        fail(target_, "cannot replace the previous run: " + reason(err) + "; the run is kept in " +
                          staging_.string());
      }
      // No exchange on this file system: the previous run steps aside first.
      const fs::path old =
          target_.parent_path() / ("." + target_.filename().string() + ".handsim-old");
      if (fs::exists(fs::symlink_status(old, ec)) && !remove_run_files(old))
        fail(old, "holds files that handsim did not write; move them");
      if (std::rename(target_.c_str(), old.c_str()) != 0 ||
          std::rename(staging_.c_str(), target_.c_str()) != 0) {
        keep_ = true;
        fail(target_, "cannot replace the previous run: " + reason(errno) +
                          "; the run is kept in " + staging_.string());
      }
      remove_run_files(old);
    } else {
      remove_run_files(staging_);  // the previous run, now at the staging path
    }
  } else if (std::rename(staging_.c_str(), target_.c_str()) != 0) {
    keep_ = true;
    fail(target_, "cannot move the run into place: " + reason(errno) + "; the run is kept in " +
                      staging_.string());
  }
  committed_ = true;
}

RunDirectory::~RunDirectory() {
  if (!committed_ && !keep_) remove_run_files(staging_);
  // lock_ then lets go.
}

}  // namespace handsim::scenario
