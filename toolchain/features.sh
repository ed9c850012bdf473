#!/usr/bin/env bash
# Feature-trimmed builds (DRR_WITH_SIDDON, DRR_WITH_TRILINEAR, DRR_WITH_LIGHTFIELD,
# DRR_WITH_REGISTRATION; README.md, "Leaving features out"), with g++:
#   --sizes  builds the firmware library (lib/ and firmware_api/ alone) for each of the 14
#            combinations that can render and prints the size of libdrr.a and of its code as a
#            Markdown table (also written to BUILD_ROOT/feature_sizes.md);
#   --tests  builds the firmware and its tests for six trimmed combinations (each feature left
#            out in turn, Siddon alone, light field and registration alone) and runs the tests.
# Without either, both. Usage: toolchain/features.sh [--sizes] [--tests] [BUILD_ROOT]
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
sizes=0 tests=0 build_root=$root/build-features
for arg in "$@"; do
  case $arg in
    --sizes) sizes=1 ;;
    --tests) tests=1 ;;
    -*) echo "usage: toolchain/features.sh [--sizes] [--tests] [BUILD_ROOT]" >&2; exit 2 ;;
    *) build_root=$arg ;;
  esac
done
if [[ $sizes == 0 && $tests == 0 ]]; then sizes=1 tests=1; fi
"$root/toolchain/setup.sh"
names=(SIDDON TRILINEAR LIGHTFIELD REGISTRATION)

# The CMake options and a short name of the combination with feature bits $1 (1 Siddon, 2
# trilinear, 4 light field, 8 registration).
options_of() {
  local bits=$1 i
  for i in 0 1 2 3; do
    if (((bits >> i) & 1)); then echo -n "-DDRR_WITH_${names[$i]}=ON "; else echo -n "-DDRR_WITH_${names[$i]}=OFF "; fi
  done
}
name_of() {
  local bits=$1 i out=""
  for i in 0 1 2 3; do
    if (((bits >> i) & 1)); then out+="${out:+ + }$(echo "${names[$i]}" | tr 'A-Z' 'a-z')"; fi
  done
  echo "$out"
}

if [[ $sizes == 1 ]]; then
  table=$build_root/feature_sizes.md
  mkdir -p "$build_root"
  {
    echo "| features | libdrr.a bytes | code + data bytes (size) | of the full build |"
    echo "| --- | ---: | ---: | ---: |"
  } >"$table"
  full=0
  for bits in 15 14 13 11 7 12 10 9 6 5 3 4 2 1; do
    dir=$build_root/lib-$bits
    echo "== library with $(name_of $bits)"
    # shellcheck disable=SC2046  # the options are words
    CC=gcc CXX=g++ "$root/toolchain/build.sh" "$dir" -DDRR_BUILD_HOST_TOOLS=OFF -DDRR_BUILD_TESTS=OFF \
      -DDRR_BUILD_TIMING=OFF $(options_of $bits) >/dev/null
    archive=$dir/firmware_api/libdrr.a
    bytes=$(stat -c %s "$archive")
    code=$(size -t "$archive" | awk '/TOTALS/ {print $4}')
    if [[ $bits == 15 ]]; then full=$code; fi
    echo "| $(name_of $bits) | $bytes | $code | $((100 * code / full))% |" >>"$table"
  done
  echo "== feature-trimmed library sizes (g++ $(g++ -dumpfullversion), Release, $(uname -m))"
  cat "$table"
fi

if [[ $tests == 1 ]]; then
  for bits in 14 13 11 7 1 12; do
    dir=$build_root/test-$bits
    echo "== firmware and tests with $(name_of $bits)"
    # shellcheck disable=SC2046
    start=$SECONDS
    CC=gcc CXX=g++ "$root/toolchain/build.sh" "$dir" -DDRR_BUILD_HOST_TOOLS=OFF $(options_of $bits) >/dev/null
    built=$SECONDS
    ctest --test-dir "$dir" --output-on-failure --timeout 600
    echo "built in $((built - start)) s, tested in $((SECONDS - built)) s"
  done
fi
