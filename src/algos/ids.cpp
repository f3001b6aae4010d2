#include "algos/ids.h"

namespace caerl::algos {

const std::vector<std::string>& algo_ids() {
  static const std::vector<std::string> ids = {"td3", "fw_td3", "cae_td3", "cae_td3_fo", "lstm_td3", "rmf"};
  return ids;
}

bool uses_cae_encoder(const std::string& algo) { return algo == "cae_td3" || algo == "cae_td3_fo"; }

}  // namespace caerl::algos
