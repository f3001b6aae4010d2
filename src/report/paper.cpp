#include "report/paper.h"

namespace caerl::report {

namespace {

struct PaperCell {
  const char* algo;
  const char* env;
  const char* obs;  // position | full
  double mean, std;
};
// Table 2 of the CAE-TD3 paper. Its "Pendulum-v4" is Pendulum-v1 (docs/experiments.md).
constexpr PaperCell kTable2[] = {
    {"cae_td3", "Ant-v4", "position", 2520.99, 317.59},   {"cae_td3", "Pendulum-v1", "position", -157.70, 11.77},
    {"cae_td3", "Hopper-v4", "position", 981.17, 66.70},  {"cae_td3", "Walker2d-v4", "position", 1907.39, 168.27},
    {"rmf", "Ant-v4", "position", 1676.61, 171.34},       {"rmf", "Pendulum-v1", "position", -178.69, 22.1},
    {"rmf", "Hopper-v4", "position", 802.22, 48.14},      {"rmf", "Walker2d-v4", "position", 1970.68, 179.72},
    {"fw_td3", "Ant-v4", "position", 725.27, 165.50},     {"fw_td3", "Pendulum-v1", "position", -160.70, 10.44},
    {"fw_td3", "Hopper-v4", "position", 591.22, 16.10},   {"fw_td3", "Walker2d-v4", "position", 303.45, 23.34},
    {"lstm_td3", "Ant-v4", "position", 1203.98, 98.37},   {"lstm_td3", "Pendulum-v1", "position", -391.33, 31.56},
    {"lstm_td3", "Hopper-v4", "position", 536.28, 17.10}, {"lstm_td3", "Walker2d-v4", "position", 679.70, 35.53},
    {"cae_td3_fo", "Ant-v4", "full", 4586.06, 97.39},     {"cae_td3_fo", "Pendulum-v1", "full", -187.78, 94.27},
    {"cae_td3_fo", "Hopper-v4", "full", 2302.01, 104.85}, {"cae_td3_fo", "Walker2d-v4", "full", 3903.26, 210.47},
    {"td3", "Ant-v4", "full", 3239.46, 219.17},           {"td3", "Pendulum-v1", "full", -154.79, 7.34},
    {"td3", "Hopper-v4", "full", 3073.67, 111.13},        {"td3", "Walker2d-v4", "full", 3326.81, 265.54},
    {"lstm_td3", "Ant-v4", "full", 3856.28, 106.30},      {"lstm_td3", "Pendulum-v1", "full", -146.91, 7.82},
    {"lstm_td3", "Hopper-v4", "full", 3136.92, 112.05},   {"lstm_td3", "Walker2d-v4", "full", 3383.26, 125.47},
};

// Table 3 (Hopper-v4, position only): parameters (paper rule) and training hours on a V100
struct PaperCost {
  const char* algo;
  long params;  // 0: "NA"
  double hours;
};
constexpr PaperCost kTable3[] = {
    {"cae_td3", 200231, 6.48}, {"rmf", 199104, 7.78}, {"lstm_td3", 150658, 4.92}, {"fw_td3", 0, 1.83}};

}  // namespace

bool paper_table2(const std::string& algo, const std::string& env, const std::string& obs, double& mean, double& std) {
  for (const auto& c : kTable2) {
    if (algo == c.algo && env == c.env && obs == c.obs) {
      mean = c.mean;
      std = c.std;
      return true;
    }
  }
  return false;
}

bool paper_table3(const std::string& algo, long& params, double& hours) {
  for (const auto& c : kTable3) {
    if (algo == c.algo) {
      params = c.params;
      hours = c.hours;
      return true;
    }
  }
  return false;
}

const std::vector<std::string>& paper_env_order() {
  static const std::vector<std::string> order = {"Ant-v4", "Pendulum-v1", "Hopper-v4", "Walker2d-v4",
                                                 "InvertedPendulum-v4"};
  return order;
}

const std::vector<std::string>& paper_algo_order() {
  static const std::vector<std::string> order = {"cae_td3", "cae_td3_fo", "rmf", "fw_td3", "td3", "lstm_td3"};
  return order;
}

}  // namespace caerl::report
