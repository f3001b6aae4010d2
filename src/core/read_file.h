// Reading a file caerl did not write in this process (a checkpoint, a run directory's files, an
// actions CSV, a report's inputs): a regular file only (a FIFO would block, a device like
// /dev/zero never ends), opened without blocking, and never more than its size on disk (or a
// cap) is allocated.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace caerl {

// the bytes of `path`; throws caerl::Error "<what> <path>: <why>" when it is missing, a directory,
// not a regular file, larger than max_bytes, or unreadable
std::string read_file(const std::string& path, const std::string& what, std::uint64_t max_bytes = UINT64_MAX);

// the same, but a missing file is std::nullopt rather than an error
std::optional<std::string> read_file_if_exists(const std::string& path, const std::string& what,
                                               std::uint64_t max_bytes = UINT64_MAX);

}  // namespace caerl
