#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Builds the libFuzzer targets (clang, ASan + UBSan) and fuzzes each for SECONDS (default 300),
# starting from its seed corpus tests/fuzz/corpus/<target>/. New inputs go to a work corpus
# (build-fuzz/corpus/<target>); a crash is written into tests/fuzz/corpus/<target>/ as
# crash-<hash>, where the replay test (ctest: fuzz_replay_<target>) runs it on every build from
# then on. Prints each target's executions, coverage and corpus size. Exits non-zero, after every
# target has run, when any of them found a crash (or a timeout or an out-of-memory), naming them.
# Usage: toolchain/fuzz.sh [SECONDS] [TARGET...]   (targets: render slab metaimage scene)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
seconds=${1:-300}
shift || true
targets=("$@")
if ((${#targets[@]} == 0)); then targets=(render slab metaimage scene); fi
build=$root/build-fuzz
# Prefixes each line with the seconds since the target started, so the log shows when coverage
# last grew (libFuzzer's own lines count executions, not time).
stamp_seconds() {
  local start=$SECONDS line
  while IFS= read -r line; do printf '%d %s\n' $((SECONDS - start)) "$line"; done
}
"$root/toolchain/setup.sh"
CC=clang CXX=clang++ cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDRR_BUILD_FUZZERS=ON \
  -DDRR_SANITIZE=address,undefined "-DCMAKE_CXX_FLAGS=-fsanitize=fuzzer-no-link" >/dev/null
cmake --build "$build" --parallel "$(nproc)" --target "${targets[@]/#/fuzz_}"
crashed=()
for t in "${targets[@]}"; do
  work=$build/corpus/$t
  mkdir -p "$work"
  echo "== fuzz_$t for $seconds s"
  ASAN_OPTIONS=detect_leaks=1 LSAN_OPTIONS=suppressions=$root/toolchain/lsan.supp "$build/tests/fuzz/fuzz_$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$root/tests/fuzz/corpus/$t/" "$work" "$root/tests/fuzz/corpus/$t" \
    2>&1 >/dev/null | stamp_seconds >"$build/fuzz_$t.log" ||
    {
      crashed+=("$t")
      echo "fuzz_$t: found a crash (see $build/fuzz_$t.log)"
      tail -40 "$build/fuzz_$t.log"
    }
  grep -E " stat::(number_of_executed_units|average_exec_per_sec|new_units_added|peak_rss_mb)|cov: " "$build/fuzz_$t.log" | tail -5 || true
  # The plateau: when coverage (edges) last grew, in seconds from the start.
  awk '{ for (i = 1; i < NF; ++i) if ($i == "cov:" && $(i + 1) + 0 > best) { best = $(i + 1) + 0; at = $1; n = $2 } }
       END { printf "coverage %d edges, last grown at %d s (%s)\n", best, at, n }' "$build/fuzz_$t.log"
done
if ((${#crashed[@]} > 0)); then
  echo "fuzz: crashes found by ${crashed[*]} (inputs in tests/fuzz/corpus/<target>/, logs in $build/fuzz_<target>.log)" >&2
  exit 1
fi
