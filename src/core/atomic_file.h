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
  std::error_code ec;
  bool written = false;
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    out.close();  // the last buffered bytes are written here: a full disk shows now
    written = !out.fail();
  }
  if (!written) {
    std::filesystem::remove(tmp, ec);  // no empty or partial .tmp left behind
    throw Error(tmp, "write failed (disk full?)");
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw Error(path, "cannot replace it: " + ec.message());
  }
}

}  // namespace caerl
