#!/usr/bin/env bash
# Fails when clang-tidy, with the checks .clang-tidy lists, warns about a torch-free translation
# unit of src/ (or a project header it includes), and prints the warnings. Units that include
# LibTorch, directly or through a project header, are skipped: they take ~15 s each.
#   scripts/check/tidy.sh [BUILD_DIR]     # BUILD_DIR holds compile_commands.json (default build/release)
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
db=$(realpath -m "${1:-$root/build/release}")
cd "$root"

tidy=${CLANG_TIDY:-}
if [[ -z $tidy ]]; then
  for c in clang-tidy clang-tidy-{20..14}; do
    if command -v "$c" >/dev/null; then tidy=$c && break; fi
  done
fi
[[ -n $tidy ]] || { echo "tidy: clang-tidy not found (Debian package clang-tidy: apt-get install clang-tidy)"; exit 1; }
if [[ ! -f $db/compile_commands.json ]]; then
  echo "tidy: no $db/compile_commands.json; make one (configure only, no build needed) with"
  echo "  cmake -S $root -B DIR -G Ninja -DCMAKE_EXPORT_COMPILE_COMMANDS=ON && scripts/check/tidy.sh DIR"
  exit 1
fi

# files that pull in LibTorch: those including <torch/...>, <ATen/...> or <c10/...>, then every
# file including one of those headers, until nothing new turns up (includes are src-relative)
declare -A torch=()
while IFS= read -r f; do torch[$f]=1; done < <(grep -rlE '^\s*#\s*include\s*<(torch|ATen|c10)/' src)
while :; do
  pats=()
  for f in "${!torch[@]}"; do [[ $f == *.h ]] && pats+=(-e "#include \"${f#src/}\""); done
  ((${#pats[@]})) || break
  n=${#torch[@]}
  while IFS= read -r f; do torch[$f]=1; done < <(grep -rlF "${pats[@]}" src || true)
  ((${#torch[@]} > n)) || break
done
files=()
while IFS= read -r f; do [[ -n ${torch[$f]:-} ]] || files+=("$f"); done < <(find src -name '*.cpp' | sort)

bad=()
for f in "${files[@]}"; do
  if ! out=$("$tidy" --quiet --config-file=.clang-tidy -p "$db" "$f" 2>&1) || grep -qE '(warning|error):' <<<"$out"; then
    printf '%s\n' "$out"
    bad+=("$f")
  fi
done
if ((${#bad[@]})); then
  echo "tidy: ${#bad[@]} of ${#files[@]} file(s) with warnings (checks in .clang-tidy):"
  printf '  %s\n' "${bad[@]}"
  exit 1
fi
echo "tidy: ${#files[@]} files clean"
