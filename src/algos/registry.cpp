// The one table of algorithms: {id, default history, factory}. algos/ids.cpp lists the same ids
// for the torch-free config layer; tests/algos/registry_test.cpp checks that the two agree.
#include <functional>

#include "algos/algorithm.h"
#include "algos/ids.h"
#include "config/schema.h"
#include "core/error.h"
#include "core/strings.h"

namespace caerl::algos {

std::unique_ptr<Algorithm> make_flat_td3(const config::RunConfig& cfg, const AlgoSpec& spec, int history);
std::unique_ptr<Algorithm> make_cae_td3(const config::RunConfig& cfg, const AlgoSpec& spec, int history);
std::unique_ptr<Algorithm> make_lstm_td3(const config::RunConfig& cfg, const AlgoSpec& spec, int history);
std::unique_ptr<Algorithm> make_rmf(const config::RunConfig& cfg, const AlgoSpec& spec, int history);

namespace {

struct Entry {
  const char* id;
  int default_history;
  std::function<std::unique_ptr<Algorithm>(const config::RunConfig&, const AlgoSpec&, int)> make;
};

const std::vector<Entry>& table() {
  static const std::vector<Entry> entries = {
      {"td3", 0, make_flat_td3},      {"fw_td3", 2, make_flat_td3},  // a window of 3 observations
      {"cae_td3", 3, make_cae_td3},   {"cae_td3_fo", 3, make_cae_td3},
      {"lstm_td3", 5, make_lstm_td3},  // memory length 5 (the reference command line)
      {"rmf", 0, make_rmf},            // the RNN state holds the past; acting sees o_t only
  };
  return entries;
}

const Entry& lookup(const std::string& name) {
  for (const auto& e : table()) {
    if (name == e.id) return e;
  }
  throw Error("unknown algorithm '" + name + "'; " + did_you_mean(name, algo_ids()));
}

}  // namespace

std::vector<std::string> registered_algorithms() {
  std::vector<std::string> ids;
  for (const auto& e : table()) ids.emplace_back(e.id);
  return ids;
}

void Algorithm::record_attention(std::vector<float>* /*sink*/) {
  std::vector<std::string> with;
  for (const auto& id : algo_ids()) {
    if (uses_cae_encoder(id)) with.push_back(id);
  }
  throw Error(name() +
              ": its actor has no attention to show; the algorithms whose actor encodes the history with "
              "attention: " +
              join(with) + " (and cae_td3's appendix variants)");
}

int history_length(const config::RunConfig& cfg) {
  const Entry& e = lookup(cfg.algo.name);
  if (cfg.algo.history >= 0) {
    const std::string why = history_problem(cfg.algo.name, cfg.algo.history);
    CAERL_CHECK(why.empty(), "algo.history: ", why, ", got ", cfg.algo.history);
    return static_cast<int>(cfg.algo.history);
  }
  return e.default_history;
}

std::unique_ptr<Algorithm> make_algorithm(const config::RunConfig& cfg, const AlgoSpec& spec) {
  return lookup(cfg.algo.name).make(cfg, spec, history_length(cfg));
}

}  // namespace caerl::algos
