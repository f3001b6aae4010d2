#include "train/checkpoint.h"

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "core/binary_io.h"
#include "core/error.h"
#include "core/read_file.h"

namespace caerl::train {

namespace {
constexpr char kMagic[8] = {'C', 'A', 'E', 'R', 'L', 'C', 'K', 'P'};
constexpr std::uint32_t kVersion = 1;

void write_all(int fd, const char* p, std::size_t n, const std::string& path) {
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      throw Error(path, std::string("write failed: ") + std::strerror(errno));
    }
    p += w;
    n -= static_cast<std::size_t>(w);
  }
}
}  // namespace

void write_checkpoint(const std::string& path, const Checkpoint& ckpt) {
  BinaryWriter head;
  head.put(kMagic);
  head.put(kVersion);
  head.put(ckpt.config_hash);
  head.put(ckpt.step);
  head.put(static_cast<std::uint32_t>(ckpt.sections.size()));
  std::uint64_t h = fnv1a(head.str().data(), head.str().size());

  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  CAERL_CHECK(fd >= 0, tmp, ": cannot create checkpoint: ", std::strerror(errno));
  try {
    write_all(fd, head.str().data(), head.str().size(), tmp);
    for (const auto& [name, bytes] : ckpt.sections) {
      BinaryWriter sh;
      sh.put_string(name);
      sh.put(static_cast<std::uint64_t>(bytes.size()));
      h = fnv1a(sh.str().data(), sh.str().size(), h);
      h = fnv1a(bytes.data(), bytes.size(), h);
      write_all(fd, sh.str().data(), sh.str().size(), tmp);
      write_all(fd, bytes.data(), bytes.size(), tmp);
    }
    write_all(fd, reinterpret_cast<const char*>(&h), sizeof h, tmp);
    CAERL_CHECK(::fsync(fd) == 0, tmp, ": fsync failed: ", std::strerror(errno));
  } catch (...) {
    ::close(fd);
    std::remove(tmp.c_str());
    throw;
  }
  ::close(fd);
  CAERL_CHECK(std::rename(tmp.c_str(), path.c_str()) == 0, path, ": rename failed: ", std::strerror(errno));
  const std::string dir = std::filesystem::path(path).parent_path().string();
  const int dfd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

Checkpoint read_checkpoint(const std::string& path) {
  // a regular file only, read in one allocation of its size (a FIFO or /dev/zero is refused)
  const std::string data = read_file(path, "checkpoint");
  const std::string what = "checkpoint " + path;
  CAERL_CHECK(
      data.size() >= sizeof kMagic + sizeof(std::uint64_t) && std::memcmp(data.data(), kMagic, sizeof kMagic) == 0,
      what, ": not a caerl checkpoint (bad magic or empty file)");
  std::uint64_t stored = 0;
  std::memcpy(&stored, data.data() + data.size() - sizeof stored, sizeof stored);
  CAERL_CHECK(fnv1a(data.data(), data.size() - sizeof stored) == stored, what,
              ": checksum mismatch: the file is truncated or corrupt");
  const std::string body = data.substr(0, data.size() - sizeof stored);
  BinaryReader r(body, what);
  r.get<std::array<char, 8>>();
  const auto version = r.get<std::uint32_t>();
  CAERL_CHECK(version == kVersion, what, ": format version ", version, ", this build reads ", kVersion);
  Checkpoint c;
  c.config_hash = r.get<std::uint64_t>();
  c.step = r.get<std::int64_t>();
  const auto n = r.get<std::uint32_t>();
  for (std::uint32_t i = 0; i < n; ++i) {
    std::string name = r.get_string();
    c.sections[name] = r.get_string();
  }
  CAERL_CHECK(r.done(), what, ": trailing bytes");
  return c;
}

}  // namespace caerl::train
