#include "render/video_writer.h"

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

#include "core/error.h"
#include "core/strings.h"
#include "render/renderer.h"

extern char** environ;

namespace caerl::render {

namespace {

// a broken pipe (ffmpeg gone) must come back as EPIPE from write(), not end the process
void ignore_sigpipe() {
  struct sigaction sa {};
  sa.sa_handler = SIG_IGN;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGPIPE, &sa, nullptr);
}

}  // namespace

VideoWriter::VideoWriter(std::string path, int width, int height, int fps)
    : path_(std::move(path)), partial_(path_ + ".partial"), width_(width), height_(height) {
  namespace fs = std::filesystem;
  CAERL_CHECK(width >= 1 && height >= 1, path_, ": frame size ", width, "x", height);
  CAERL_CHECK(fps >= 1 && fps <= 1000, path_, ": frame rate ", fps, " (1..1000 frames per second)");
  std::error_code ec;
  CAERL_CHECK(!fs::is_directory(path_, ec), path_, ": is a directory; give a file name (FILE.mp4)");
  // the partial file is created here, so that an unwritable place is refused before any work
  {
    const int fd = ::open(partial_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    CAERL_CHECK(fd >= 0, path_, ": cannot write the video (", std::strerror(errno), ")");
    ::close(fd);
  }
  std::FILE* log = std::tmpfile();
  if (log == nullptr) {
    ::unlink(partial_.c_str());
    throw Error(path_ + ": cannot create a temporary file for ffmpeg's messages (" + std::strerror(errno) + ")");
  }
  log_ = ::dup(fileno(log));
  std::fclose(log);
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) {
    abort();
    throw Error(path_ + ": cannot create a pipe to ffmpeg (" + std::strerror(errno) + ")");
  }
  // ffmpeg pads an odd width or height to even, which H.264's 4:2:0 chroma needs
  const std::string size = std::to_string(width) + "x" + std::to_string(height);
  std::vector<std::string> args = {"ffmpeg",
                                   "-hide_banner",
                                   "-loglevel",
                                   "error",
                                   "-y",
                                   "-f",
                                   "rawvideo",
                                   "-pix_fmt",
                                   "rgb24",
                                   "-video_size",
                                   size,
                                   "-framerate",
                                   std::to_string(fps),
                                   "-i",
                                   "pipe:0",
                                   "-an",
                                   "-vf",
                                   "pad=ceil(iw/2)*2:ceil(ih/2)*2",
                                   "-c:v",
                                   "libx264",
                                   "-preset",
                                   "veryfast",
                                   "-crf",
                                   "20",
                                   "-pix_fmt",
                                   "yuv420p",
                                   "-r",
                                   std::to_string(fps),
                                   "-movflags",
                                   "+faststart",
                                   "-f",
                                   "mp4",
                                   partial_};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[0], STDIN_FILENO);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, log_, STDERR_FILENO);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  // its own process group: a terminal's Ctrl-C reaches caerl, which stops ffmpeg itself; the
  // signal mask and dispositions of a caerl thread (StopSignal blocks SIGINT) are not inherited
  sigset_t none, defaults;
  sigemptyset(&none);
  sigemptyset(&defaults);
  for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGPIPE}) sigaddset(&defaults, sig);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  posix_spawnattr_setpgroup(&attr, 0);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  pid_t pid = -1;
  const int rc = posix_spawnp(&pid, "ffmpeg", &actions, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  ::close(fds[0]);
  pipe_ = fds[1];
  if (rc != 0) {
    abort();
    throw Unavailable("video encoding needs ffmpeg (" + std::string(std::strerror(rc)) +
                      "); install the Debian package ffmpeg (./scripts/setup.sh does)");
  }
  pid_ = pid;
  ignore_sigpipe();
}

VideoWriter::~VideoWriter() {
  if (!finished_) abort();
}

void VideoWriter::abort() noexcept {
  if (pipe_ >= 0) ::close(pipe_);
  pipe_ = -1;
  if (pid_ > 0) {
    ::kill(static_cast<pid_t>(pid_), SIGKILL);
    int status = 0;
    while (::waitpid(static_cast<pid_t>(pid_), &status, 0) < 0 && errno == EINTR) {
    }
  }
  pid_ = -1;
  if (log_ >= 0) ::close(log_);
  log_ = -1;
  ::unlink(partial_.c_str());
}

std::string VideoWriter::ffmpeg_message() const {
  if (log_ < 0) return "";
  std::string text;
  char buf[4096];
  ssize_t n = 0;
  off_t at = 0;
  while ((n = ::pread(log_, buf, sizeof buf, at)) > 0 && text.size() < 65536) {
    text.append(buf, static_cast<std::size_t>(n));
    at += n;
  }
  return trim(text);
}

void VideoWriter::write(const std::uint8_t* rgb) {
  CAERL_CHECK(pipe_ >= 0 && !finished_, path_, ": the video is closed");
  const std::size_t total = static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_) * 3;
  std::size_t done = 0;
  while (done < total) {
    const ssize_t n = ::write(pipe_, rgb + done, total - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = errno;
      // ffmpeg has gone: wait for it, so that its message is complete
      ::close(pipe_);
      pipe_ = -1;
      int status = 0;
      while (::waitpid(static_cast<pid_t>(pid_), &status, 0) < 0 && errno == EINTR) {
      }
      pid_ = -1;
      const std::string msg = ffmpeg_message();
      abort();
      throw Error(path_ + ": ffmpeg stopped taking frames at frame " + std::to_string(frames_ + 1) + " (" +
                  std::strerror(err) + ")" + (msg.empty() ? "" : ": " + msg));
    }
    done += static_cast<std::size_t>(n);
  }
  ++frames_;
}

void VideoWriter::finish() {
  CAERL_CHECK(!finished_, path_, ": finished twice");
  if (frames_ == 0) {
    abort();
    throw Error(path_ + ": no frames to write");
  }
  ::close(pipe_);
  pipe_ = -1;
  int status = 0;
  while (::waitpid(static_cast<pid_t>(pid_), &status, 0) < 0 && errno == EINTR) {
  }
  pid_ = -1;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    const std::string msg = ffmpeg_message();
    abort();
    throw Error(path_ + ": ffmpeg failed (" +
                (WIFEXITED(status) ? "exit status " + std::to_string(WEXITSTATUS(status))
                                   : "signal " + std::to_string(WTERMSIG(status))) +
                ")" + (msg.empty() ? "" : ": " + msg));
  }
  if (::rename(partial_.c_str(), path_.c_str()) != 0) {
    const int err = errno;
    abort();
    throw Error(path_ + ": cannot move the finished video into place (" + std::strerror(err) + ")");
  }
  ::close(log_);
  log_ = -1;
  finished_ = true;
}

}  // namespace caerl::render
