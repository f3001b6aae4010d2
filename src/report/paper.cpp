#include "report/paper.h"

#include <map>
#include <tuple>

#include <yaml-cpp/yaml.h>

#include "core/error.h"

namespace caerl::report {

extern const char* const kPaperReferenceYaml;  // src/report/paper_reference.yaml, compiled in

namespace {

struct PaperReference {
  std::map<std::tuple<std::string, std::string, std::string>, std::pair<double, double>> table2;  // algo, env, obs
  std::map<std::string, std::pair<long, double>> table3;  // algo: params (0: "NA"), hours
  std::vector<std::string> env_order, algo_order;
};

PaperReference parse_reference() {
  PaperReference p;
  try {
    const YAML::Node root = YAML::Load(kPaperReferenceYaml);
    for (const auto& obs : root["table2"]) {
      for (const auto& algo : obs.second) {
        for (const auto& cell : algo.second) {
          CAERL_CHECK(cell.second.IsSequence() && cell.second.size() == 2, "table2 cell is not [mean, std]");
          p.table2[{algo.first.as<std::string>(), cell.first.as<std::string>(), obs.first.as<std::string>()}] = {
              cell.second[0].as<double>(), cell.second[1].as<double>()};
        }
      }
    }
    for (const auto& row : root["table3"]) {
      const YAML::Node params = row.second["params"];
      p.table3[row.first.as<std::string>()] = {params.IsNull() ? 0L : params.as<long>(),
                                               row.second["hours"].as<double>()};
    }
    p.env_order = root["env_order"].as<std::vector<std::string>>();
    p.algo_order = root["algo_order"].as<std::vector<std::string>>();
  } catch (const std::exception& e) {
    throw Error(std::string("the compiled-in paper_reference.yaml: ") + e.what());
  }
  return p;
}

const PaperReference& reference() {
  static const PaperReference p = parse_reference();
  return p;
}

}  // namespace

bool paper_table2(const std::string& algo, const std::string& env, const std::string& obs, double& mean, double& std) {
  const auto& t = reference().table2;
  const auto it = t.find({algo, env, obs});
  if (it == t.end()) return false;
  mean = it->second.first;
  std = it->second.second;
  return true;
}

bool paper_table3(const std::string& algo, long& params, double& hours) {
  const auto& t = reference().table3;
  const auto it = t.find(algo);
  if (it == t.end()) return false;
  params = it->second.first;
  hours = it->second.second;
  return true;
}

const std::vector<std::string>& paper_env_order() { return reference().env_order; }

const std::vector<std::string>& paper_algo_order() { return reference().algo_order; }

}  // namespace caerl::report
