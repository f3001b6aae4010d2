#include "algos/ids.h"

namespace caerl::algos {

const std::vector<std::string>& algo_ids() {
  static const std::vector<std::string> ids = {"td3", "fw_td3", "cae_td3", "cae_td3_fo", "lstm_td3", "rmf"};
  return ids;
}

bool uses_cae_encoder(const std::string& algo) { return algo == "cae_td3" || algo == "cae_td3_fo"; }

bool has_independent_critics(const std::string& algo) {
  return algo == "td3" || algo == "fw_td3" || uses_cae_encoder(algo);
}

bool uses_td3_core(const std::string& algo) { return has_independent_critics(algo) || algo == "lstm_td3"; }

std::string history_problem(const std::string& algo, long long history) {
  if (algo == "td3" && history > 0) return "td3 sees the current observation only (history 0); use fw_td3 for a window";
  if (algo == "rmf" && history > 0) {
    return "rmf summarises the past in its RNN state (history 0; its training subsequences are algo.rmf.seq_len "
           "steps)";
  }
  if (algo == "lstm_td3" && history < 1) return "lstm_td3 needs a history of at least 1 step";
  return "";
}

}  // namespace caerl::algos
