#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Feature-trimmed builds (the DRR_WITH_* options, one folder of lib/drr/ each, read from
# lib/features.cmake; docs/building.md, "Leaving features out"), with g++:
#   --sizes  builds the firmware library (lib/ and firmware_api/ alone) for every combination that
#            can render and prints the size of libdrr.a and of its code as a Markdown table (also
#            written to BUILD_ROOT/feature_sizes.md);
#   --tests  builds the firmware and its tests for six trimmed combinations (each feature left
#            out in turn, Siddon alone, light field and registration alone) and runs the tests.
# Without either, both; then a combination that is tested is built once, with its tests, and its
# size read from that build. Usage: toolchain/features.sh [--sizes] [--tests] [BUILD_ROOT]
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

# The features in the order of their bits (1, 2, 4, ...), and which of them render.
features=$(cmake -P "$root/lib/features.cmake")
names=() renders=0
while read -r name kind; do
  if [[ $kind == renders ]]; then renders=$((renders | (1 << ${#names[@]}))); fi
  names+=("$name")
done <<<"$features"
count=${#names[@]}
all=$(((1 << count) - 1))
bit_of() { local i; for i in "${!names[@]}"; do [[ ${names[$i]} == "$1" ]] && { echo $((1 << i)); return; }; done; exit 3; }
options_of() {
  local bits=$1 i
  for i in "${!names[@]}"; do
    if (((bits >> i) & 1)); then echo -n "-DDRR_WITH_${names[$i]}=ON "; else echo -n "-DDRR_WITH_${names[$i]}=OFF "; fi
  done
}
name_of() {
  local bits=$1 i out=""
  for i in "${!names[@]}"; do
    if (((bits >> i) & 1)); then out+="${out:+ + }$(echo "${names[$i]}" | tr 'A-Z' 'a-z')"; fi
  done
  echo "$out"
}
popcount() { local b=$1 n=0; while ((b)); do n=$((n + (b & 1))); b=$((b >> 1)); done; echo $n; }

# Every combination that can render, most features first; the tested ones.
combinations=()
for ((n = count; n >= 1; --n)); do
  for ((bits = all; bits >= 1; --bits)); do
    if (($(popcount $bits) == n && (bits & renders) != 0)); then combinations+=("$bits"); fi
  done
done
tested=()
for name in "${names[@]}"; do tested+=($((all & ~$(bit_of "$name")))); done  # each left out in turn
tested+=("$(bit_of SIDDON)")                                                   # exact ray casting alone
tested+=($(($(bit_of LIGHTFIELD) | $(bit_of REGISTRATION))))                   # a light-field controller
is_tested() { local t; for t in "${tested[@]}"; do [[ $t == "$1" ]] && return 0; done; return 1; }

if [[ $sizes == 1 ]]; then
  mkdir -p "$build_root"
  table=$build_root/feature_sizes.md
  {
    echo "| features | libdrr.a bytes | code + data bytes (size) | of the full build |"
    echo "| --- | ---: | ---: | ---: |"
  } >"$table"
fi
full=0
for bits in "${combinations[@]}"; do
  with_tests=0
  if [[ $tests == 1 ]] && is_tested "$bits"; then with_tests=1; fi
  if [[ $sizes == 0 && $with_tests == 0 ]]; then continue; fi
  if [[ $with_tests == 1 ]]; then
    dir=$build_root/test-$bits
    echo "== firmware and tests with $(name_of "$bits")"
    start=$SECONDS
    # shellcheck disable=SC2046  # the options are words
    CC=gcc CXX=g++ "$root/toolchain/build.sh" "$dir" -DDRR_BUILD_HOST_TOOLS=OFF $(options_of "$bits") >/dev/null
    built=$SECONDS
    ctest --test-dir "$dir" --output-on-failure --timeout 600 -j "$(nproc)"
    echo "built in $((built - start)) s, tested in $((SECONDS - built)) s"
  else
    dir=$build_root/lib-$bits
    echo "== library with $(name_of "$bits")"
    # shellcheck disable=SC2046
    CC=gcc CXX=g++ "$root/toolchain/build.sh" "$dir" -DDRR_BUILD_HOST_TOOLS=OFF -DDRR_BUILD_TESTS=OFF \
      -DDRR_BUILD_TIMING=OFF $(options_of "$bits") >/dev/null
  fi
  if [[ $sizes == 1 ]]; then
    archive=$dir/firmware_api/libdrr.a
    bytes=$(stat -c %s "$archive")
    code=$(size -t "$archive" | awk '/TOTALS/ {print $4}')
    if [[ $bits == "$all" ]]; then full=$code; fi
    echo "| $(name_of "$bits") | $bytes | $code | $((100 * code / full))% |" >>"$table"
  fi
done
if [[ $sizes == 1 ]]; then
  echo "== feature-trimmed library sizes (g++ $(g++ -dumpfullversion), Release, $(uname -m))"
  cat "$table"
fi
