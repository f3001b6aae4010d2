// Finding the MJCF assets at run time.
#pragma once

#include <string>
#include <vector>

namespace caerl::envs {

// Directories searched for `file`, in order: `override_dir` alone when it is non-empty; else
// $CAERL_ASSETS alone when set; else the source tree's src/envs/assets (build-tree runs) and
// <prefix>/share/caerl/assets next to the executable (installed runs).
std::vector<std::string> asset_search_path(const std::string& override_dir);
// the full path of `file`; throws caerl::Error naming every path tried
std::string find_asset(const std::string& file, const std::string& override_dir = "");

}  // namespace caerl::envs
