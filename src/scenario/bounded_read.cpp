#include "bounded_read.h"

#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "handsim/scenario/load_error.h"

namespace handsim::scenario {
namespace {

class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }

 private:
  int fd_;
};

}  // namespace

std::string read_bounded(const std::string& path, std::size_t max_bytes) {
  const auto fail = [&](const std::string& what) -> LoadError {
    return LoadError(path + ": " + what);
  };
  // Non-blocking to open, so that a FIFO nobody writes does not hang the open; blocking
  // again to read.
  const Fd fd(::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC));
  if (fd.get() < 0) throw fail(std::string("cannot open file: ") + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0) throw fail(std::string("cannot read: ") + std::strerror(errno));
  if (S_ISDIR(st.st_mode)) throw fail("cannot open file: it is a directory");
  const int flags = ::fcntl(fd.get(), F_GETFL);
  if (flags >= 0) ::fcntl(fd.get(), F_SETFL, flags & ~O_NONBLOCK);
  if (S_ISREG(st.st_mode) && static_cast<std::size_t>(st.st_size) > max_bytes)
    throw fail(std::to_string(st.st_size) + " bytes; at most " + std::to_string(max_bytes) +
               " are read");
  std::string text;
  if (S_ISREG(st.st_mode)) text.reserve(static_cast<std::size_t>(st.st_size));
  char buf[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd.get(), buf, sizeof buf);
    if (n < 0) {
      if (errno == EINTR) continue;
      // Non-blocking still (fcntl failed): a FIFO whose writer has not written.
      if (errno == EAGAIN) break;
      throw fail(std::string("read error: ") + std::strerror(errno));
    }
    if (n == 0) break;
    if (text.size() + static_cast<std::size_t>(n) > max_bytes)
      throw fail("more than " + std::to_string(max_bytes) + " bytes");
    text.append(buf, static_cast<std::size_t>(n));
  }
  return text;
}

}  // namespace handsim::scenario
