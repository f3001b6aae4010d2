// One algorithm as the program knows it: what the config layer needs (config::AlgoTraits: id,
// default history and its rule, preset, traits, checks), how to build it, and its Python
// reference update for `caerl bench update --python`. Each algorithm defines its descriptor in
// its own algos/<id>.cpp; the registry (algos/registry.cpp) is the list of them. Torch-free.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "algos/algorithm.h"
#include "config/algo_traits.h"

namespace caerl::algos {

// builds the algorithm for `cfg` with history length `history` (the registry has checked it)
using Factory = std::function<std::unique_ptr<Algorithm>(const config::RunConfig&, const AlgoSpec&, int history)>;

// what the Python reference script of an update (scripts/bench/) is given
struct PythonReferenceInput {
  const config::RunConfig* cfg = nullptr;
  int obs_dim = 0, act_dim = 0, history = 0, sequence_length = 0, batch = 0;
};

struct PythonReference {
  std::string script;  // its file under scripts/bench/; "" when the algorithm has none
  std::string name;    // the update it names in its rate line "python <name>: <rate> updates/s"
  // its size arguments ("--obs-dim 15 --act-dim 3 --batch 256"), or "" with *why set when the
  // reference cannot run this config
  std::function<std::string(const PythonReferenceInput&, std::string* why)> args;
};

struct Descriptor {
  config::AlgoTraits traits;
  Factory make;
  PythonReference python;
};

// the registry: every algorithm, in the order `caerl algos` lists them
const std::vector<Descriptor>& descriptors();
// an unknown id throws caerl::Error listing the known ones
const Descriptor& descriptor(const std::string& id);

}  // namespace caerl::algos
