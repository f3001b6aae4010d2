#include "train/run_lock.h"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <string>
#include <sys/file.h>
#include <unistd.h>

#include "core/error.h"

namespace caerl::train {

namespace {
std::string lock_path(const std::string& dir) { return dir + "/.lock"; }

long read_pid(int fd) {
  char buf[32] = {};
  const ssize_t n = pread(fd, buf, sizeof buf - 1, 0);
  return n > 0 ? std::strtol(buf, nullptr, 10) : 0;
}
}  // namespace

RunDirLock::RunDirLock(const std::string& run_dir) {
  const std::string p = lock_path(run_dir);
  fd_ = ::open(p.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  CAERL_CHECK(fd_ >= 0, p, ": cannot open the run lock: ", std::strerror(errno));
  // a status probe (run_dir_locked) holds a shared lock for a moment: try again for ~0.2 s
  // before calling the directory busy
  int rc = -1, err = 0;
  for (int attempt = 0; attempt < 20; ++attempt) {
    rc = ::flock(fd_, LOCK_EX | LOCK_NB);
    err = errno;
    if (rc == 0 || err != EWOULDBLOCK) break;
    ::usleep(10000);
  }
  if (rc != 0) {
    const long pid = read_pid(fd_);
    ::close(fd_);
    fd_ = -1;
    if (err == EWOULDBLOCK) {
      throw Error(run_dir, "run directory is in use by another caerl process (pid " + std::to_string(pid) +
                               "); wait for it or stop it first");
    }
    throw Error(p, std::string("cannot lock the run directory: ") + std::strerror(err));
  }
  const std::string pid = std::to_string(static_cast<long>(::getpid())) + "\n";
  if (::ftruncate(fd_, 0) == 0) {
    [[maybe_unused]] const ssize_t n = ::pwrite(fd_, pid.data(), pid.size(), 0);
  }
}

RunDirLock::~RunDirLock() {
  if (fd_ >= 0) ::close(fd_);  // closing releases the lock
}

RunDirLock::RunDirLock(RunDirLock&& o) noexcept : fd_(o.fd_) { o.fd_ = -1; }

RunDirLock& RunDirLock::operator=(RunDirLock&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = o.fd_;
    o.fd_ = -1;
  }
  return *this;
}

bool run_dir_locked(const std::string& run_dir, long* pid) {
  const int fd = ::open(lock_path(run_dir).c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool locked = ::flock(fd, LOCK_SH | LOCK_NB) != 0 && errno == EWOULDBLOCK;
  if (locked && pid) *pid = read_pid(fd);
  ::close(fd);
  return locked;
}

}  // namespace caerl::train
