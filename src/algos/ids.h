// The algorithm ids, torch-free (the config layer validates against them; algos/registry.cpp
// must provide a factory for each).
#pragma once

#include <string>
#include <vector>

namespace caerl::algos {

const std::vector<std::string>& algo_ids();

// the algorithms built on the CAE history encoder (algo.cae.* applies to them)
bool uses_cae_encoder(const std::string& algo);

}  // namespace caerl::algos
