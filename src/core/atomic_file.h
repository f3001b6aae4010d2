// Whole-file writes that a reader (or a crash) never sees half done. Torch-free, header-only.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.h"

namespace caerl {

// writes `text` to `path`.tmp, then renames it over `path`: a reader sees the old file or the new
// one. Throws caerl::Error naming the temp file when the write fails (disk full), leaving `path`
inline void write_file_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    out << text;
    CAERL_CHECK(out.good(), tmp, ": write failed (disk full?)");
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace caerl
