#include "core/read_file.h"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/error.h"

namespace caerl {

namespace {
std::string size_text(std::uint64_t n) {
  if (n >= (1ull << 20)) return std::to_string(n >> 20) + " MiB";
  if (n >= (1ull << 10)) return std::to_string(n >> 10) + " KiB";
  return std::to_string(n) + " bytes";
}

struct Fd {
  int fd;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};
}  // namespace

std::optional<std::string> read_file_if_exists(const std::string& path, const std::string& what,
                                               std::uint64_t max_bytes) {
  const std::string where = (what.empty() ? "" : what + " ") + path;
  CAERL_CHECK(!path.empty(), what, ": an empty path");
  // O_NONBLOCK: opening a FIFO does not wait for a writer (it is refused below, by its type)
  Fd f{::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC)};
  if (f.fd < 0) {
    if (errno == ENOENT) return std::nullopt;
    throw Error(where, std::string("cannot open: ") + std::strerror(errno));
  }
  struct stat st {};
  CAERL_CHECK(::fstat(f.fd, &st) == 0, where, ": cannot stat: ", std::strerror(errno));
  CAERL_CHECK(!S_ISDIR(st.st_mode), where, ": is a directory");
  CAERL_CHECK(S_ISREG(st.st_mode), where, ": not a regular file (a device, FIFO or socket)");
  const auto size = static_cast<std::uint64_t>(st.st_size);
  CAERL_CHECK(size <= max_bytes, where, ": ", size_text(size), ", larger than the ", size_text(max_bytes),
              " such a file can be");
  std::string data(static_cast<std::size_t>(size), '\0');
  std::size_t got = 0;
  while (got < data.size()) {  // a file that shrinks while read ends early; one that grows is cut at its size
    const ssize_t n = ::read(f.fd, data.data() + got, data.size() - got);
    if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    CAERL_CHECK(n >= 0, where, ": read error: ", std::strerror(errno));
    if (n == 0) break;
    got += static_cast<std::size_t>(n);
  }
  data.resize(got);
  return data;
}

std::string read_file(const std::string& path, const std::string& what, std::uint64_t max_bytes) {
  auto data = read_file_if_exists(path, what, max_bytes);
  CAERL_CHECK(data.has_value(), (what.empty() ? "" : what + " "), path, ": no such file");
  return std::move(*data);
}

}  // namespace caerl
