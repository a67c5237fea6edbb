// The output directory of a run, written so that nothing is lost or mixed:
//   - A lock beside DIR (`.DIR.handsim-lock`, flock) lets one live run at a time write to
//     DIR; a second one fails at once, naming the holder's pid.
//   - The run writes into a staging directory beside DIR (`.DIR.handsim-staging`, the same
//     file system), marked as handsim's own by a file `.handsim-run`.
//   - commit() puts the staging directory in DIR's place in one rename (an exchange with
//     the previous run under --force), then deletes the previous run.
//   - Only files that handsim writes, in a directory that carries the marker, are ever
//     deleted: a DIR with anything else in it is refused, with or without --force. The
//     plots that tools/plot_run.py adds (plots/*.png) count as the run's.
// A run that is killed leaves DIR as it was and its staging directory, which the next
// run into DIR removes (it holds the lock, so no live run owns it).
#pragma once

#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace handsim::scenario {

// A run's outputs cannot go where they were asked to (a file there, a held lock, files
// that are not handsim's, no permission). The message names the path and the reason.
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
// A write that failed during the run (disk full, I/O error): the message gives the
// system's reason.
class WriteError : public OutputError {
 public:
  using OutputError::OutputError;
};

// The lock beside a run's directory DIR (`.DIR.handsim-lock`, flock), held by the one
// process that writes there: a run, or `handsim report`. Its holder removes the file as
// it lets go.
class RunLock {
 public:
  // `dir`: DIR as resolve_run_path() gives it; `shown`: DIR as messages name it. Throws
  // OutputError naming the holder's pid when another process holds the lock, with
  // `otherwise` as the alternative to waiting ("choose another --out"), if any.
  RunLock(const std::filesystem::path& dir, const std::filesystem::path& shown,
          const std::string& otherwise = "");
  ~RunLock();
  RunLock(const RunLock&) = delete;
  RunLock& operator=(const RunLock&) = delete;

 private:
  std::filesystem::path path_;
  int fd_ = -1;
};

// `requested` as the lock and the run name it: absolute and normal, without a trailing
// '/', a symbolic link (to a directory) followed. Throws OutputError for the root
// directory, a dangling link or something that is not a directory.
std::filesystem::path resolve_run_path(const std::filesystem::path& requested);

class RunDirectory {
 public:
  // Takes the lock and prepares an empty staging directory for `target`. Throws
  // OutputError when `target` cannot receive a run (see above); `force` allows a
  // previous handsim run there to be replaced by commit().
  RunDirectory(const std::filesystem::path& target, bool force);
  // Without commit(), removes the staging directory's files (they are this run's) and
  // releases the lock; `target` is untouched.
  ~RunDirectory();
  RunDirectory(const RunDirectory&) = delete;
  RunDirectory& operator=(const RunDirectory&) = delete;

  const std::filesystem::path& staging() const { return staging_; }
  const std::filesystem::path& target() const { return target_; }

  // Moves the staging directory to `target` (atomically where the file system can
  // exchange two directories) and deletes the run it replaced. Throws OutputError.
  void commit();

  // The marker file that makes a directory handsim's own.
  static constexpr const char* kMarker = ".handsim-run";

 private:
  std::filesystem::path target_, staging_;
  std::optional<RunLock> lock_;
  bool committed_ = false;
  bool keep_ = false;  // commit() failed after the run ended: its outputs stay in staging_
};

// What stands in `dir` that handsim did not write (up to `max` names, relative paths):
// empty for a directory that carries the marker and holds only a run's files, or for an
// empty directory.
std::vector<std::string> foreign_entries(const std::filesystem::path& dir, std::size_t max = 3);

// Writes `text` to `path` through a temporary file beside it and a rename: readers never
// see half of it. Throws WriteError.
void write_atomically(const std::filesystem::path& path, const std::string& text);

// Deletes a run's files (only the names a run writes) from a directory that carries the
// marker, then the directory itself if it is empty. Returns false if anything is left.
bool remove_run_files(const std::filesystem::path& dir);

}  // namespace handsim::scenario
