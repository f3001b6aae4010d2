// Checkpoint files: named binary sections behind a header (magic, version, config hash, step)
// and a trailing checksum. Written atomically: temp file, fsync, rename, fsync of the directory,
// so a crash mid-write never corrupts the last good checkpoint.
#pragma once

#include <cstdint>
#include <map>
#include <string>

namespace caerl::train {

struct Checkpoint {
  std::uint64_t config_hash = 0;
  std::int64_t step = 0;
  std::map<std::string, std::string> sections;
};

void write_checkpoint(const std::string& path, const Checkpoint& ckpt);
// throws caerl::Error naming the file when it is missing, truncated or corrupt
Checkpoint read_checkpoint(const std::string& path);

}  // namespace caerl::train
