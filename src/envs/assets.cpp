#include "envs/assets.h"

#include <cstdlib>
#include <filesystem>

#include "core/error.h"

#ifndef CAERL_SOURCE_ASSET_DIR
#define CAERL_SOURCE_ASSET_DIR ""
#endif

namespace caerl::envs {

namespace fs = std::filesystem;

namespace {
std::string executable_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string{} : exe.parent_path().string();
}
}  // namespace

std::vector<std::string> asset_search_path(const std::string& override_dir) {
  if (!override_dir.empty()) return {override_dir};
  if (const char* env = std::getenv("CAERL_ASSETS"); env && *env) return {env};
  std::vector<std::string> dirs;
  if (*CAERL_SOURCE_ASSET_DIR) dirs.emplace_back(CAERL_SOURCE_ASSET_DIR);
  const std::string exe = executable_dir();
  if (!exe.empty()) dirs.push_back((fs::path(exe) / ".." / "share" / "caerl" / "assets").string());
  return dirs;
}

std::string find_asset(const std::string& file, const std::string& override_dir) {
  std::string tried;
  for (const auto& dir : asset_search_path(override_dir)) {
    const fs::path p = fs::path(dir) / file;
    std::error_code ec;
    if (fs::is_regular_file(p, ec)) return p.string();
    tried += "\n  " + p.string();
  }
  throw Error("asset '" + file + "' not found; tried:" + tried +
              "\n(set CAERL_ASSETS or env.assets to the directory holding the MJCF files)");
}

}  // namespace caerl::envs
