#include "config/schema.h"

#include "config/algo_traits.h"
#include "config/yaml_reader.h"

namespace caerl::config {

void resolve(RunConfig& c) {
  if (!c.train.start_steps) {
    if (const AlgoTraits* a = find_algorithm(c.algo.name); a && a->start_steps) {
      c.train.start_steps = a->start_steps(c.env.id);
    } else {
      // reference TD3 warm-up: 25,000 uniform-random steps, 1,000 on the short pendulum tasks
      const bool pendulum = c.env.id == "Pendulum-v1" || c.env.id == "InvertedPendulum-v4";
      c.train.start_steps = pendulum ? 1'000 : 25'000;
    }
  }
}

bool operator==(const RunConfig& a, const RunConfig& b) { return to_yaml(a, false) == to_yaml(b, false); }

bool operator!=(const RunConfig& a, const RunConfig& b) { return !(a == b); }

namespace {

struct PathLister {
  std::string prefix;
  std::vector<std::string>* out;

  template <class T, class... Rest>
  void field(const char* name, T&, const Rest&...) {
    out->push_back(prefix + name);
  }
  template <class S>
  void section(const char* name, S& sub, const char*) {
    PathLister child{prefix + name + ".", out};
    sub.visit(child);
  }
};

}  // namespace

std::vector<std::string> field_paths() {
  std::vector<std::string> paths;
  RunConfig c;
  PathLister lister{"", &paths};
  c.visit(lister);
  return paths;
}

}  // namespace caerl::config
