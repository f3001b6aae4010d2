// A scratch directory for tests that need files.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

namespace caerl::test {

// a scratch directory under the current one (ctest: the build tree), removed at scope exit;
// paths in messages are relative to the current directory, as a user would write them
class TempDir {
 public:
  explicit TempDir(const std::string& prefix) : path_(prefix + "_tmp_" + std::to_string(::getpid())) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  // writes `text` to <dir>/<rel> and returns that path
  std::string write(const std::string& rel, const std::string& text) const {
    const std::string p = path_ + "/" + rel;
    std::filesystem::create_directories(std::filesystem::path(p).parent_path());
    std::ofstream(p) << text;
    return p;
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace caerl::test
