// Per-algorithm defaults: each algorithm's own paper/reference settings, laid under the user's
// files (built-in defaults < algorithm preset < config files < --set). So
// `caerl print-config --set algo.name=lstm_td3` shows LSTM-TD3's defaults, and a file that sets
// only `algo.name` gets them too. Torch-free.
#pragma once

#include <string>

namespace caerl::config {

// YAML text of the preset for an algorithm id ("" when it has none)
std::string algo_preset(const std::string& algo_name);

}  // namespace caerl::config
