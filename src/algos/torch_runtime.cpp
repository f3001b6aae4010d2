#include "algos/torch_runtime.h"

#include <fstream>
#include <string>

#include <ATen/Parallel.h>

namespace caerl::algos {

void set_torch_threads(int threads) {
  at::set_num_threads(threads);
  static bool interop_set = false;  // may only be set once, before any inter-op work
  if (!interop_set) {
    at::set_num_interop_threads(1);
    interop_set = true;
  }
}

int torch_threads() { return at::get_num_threads(); }

std::string blas_library() {
  std::ifstream maps("/proc/self/maps");
  std::string line, found;
  while (std::getline(maps, line)) {
    const auto slash = line.find('/');
    if (slash == std::string::npos) continue;
    const std::string path = line.substr(slash);
    if (path.find("libblas") != std::string::npos || path.find("openblas") != std::string::npos ||
        path.find("libmkl") != std::string::npos || path.find("blis") != std::string::npos) {
      found = path;
      if (path.find("openblas") != std::string::npos) break;
    }
  }
  return found;
}

bool blas_is_reference() {
  const std::string lib = blas_library();
  return !lib.empty() && lib.find("openblas") == std::string::npos && lib.find("mkl") == std::string::npos &&
         lib.find("blis") == std::string::npos;
}

}  // namespace caerl::algos
