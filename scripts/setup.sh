#!/usr/bin/env bash
# Installs caerl's build and run dependencies from Debian packages (idempotent; silent when all is there).
# Why each package is needed: docs/dependencies.md.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libtorch-dev            # LibTorch 1.13 (CPU): networks and optimisers
  libopenblas0-openmp     # fast BLAS behind libblas.so.3 (reference BLAS is ~40x slower)
  libmujoco-dev libqhull-dev  # MuJoCo 2.2.2; its CMake config needs qhull
  libyaml-cpp-dev         # experiment files
  libspdlog-dev           # logging
  libcli11-dev            # command line
  catch2                  # tests (v2)
  python3-torch python3-numpy python3-matplotlib  # Python reference benchmarks and plots (/usr/bin/python3)
  time procps             # the tests: /usr/bin/time (memory bounds), pgrep (orphaned runs)
  clang-format git        # the tests: the layout check (scripts/check/format.sh) over the tracked files
  libosmesa6 ffmpeg       # videos: Mesa's software OpenGL (offscreen, no display or GPU) and the H.264 encoder
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  sudo_cmd=()
  [[ $(id -u) -ne 0 ]] && sudo_cmd=(sudo)
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -qq
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# libtorch resolves libblas.so.3 through alternatives: make sure it is OpenBLAS, not the reference BLAS.
blas=$(readlink -f /usr/lib/x86_64-linux-gnu/libblas.so.3 2>/dev/null || true)
case "$blas" in
  *openblas*) ;;
  *)
    alt=$(update-alternatives --list libblas.so.3-x86_64-linux-gnu 2>/dev/null | grep openblas | head -n1 || true)
    if [[ -n "$alt" ]]; then
      echo "setup: switching libblas.so.3 from '${blas:-none}' to $alt"
      sudo_cmd=()
      [[ $(id -u) -ne 0 ]] && sudo_cmd=(sudo)
      "${sudo_cmd[@]}" update-alternatives --set libblas.so.3-x86_64-linux-gnu "$alt" >/dev/null
    else
      echo "setup: warning: libblas.so.3 is '${blas:-missing}', not OpenBLAS; training will be slow" >&2
    fi
    ;;
esac
