#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The light-field report on the validation set (issue 18; docs/benchmarks.md, "Light fields on
# the validation set"), into OUT_DIR (default out/validation; the phantoms and scenes are written
# there first by validation_set.sh):
#   1. sweep.{md,csv,svg}: every CT and view, default and wide search space, the default slab
#      sampling (10 / 0.75 mm, u16): slab bytes, ms per DRR of light field, Siddon and trilinear,
#      PSNR against Siddon and against trilinear at a 0.5 mm step (the smooth reference).
#   1b. sweep-fit2.{md,csv,svg}: the same slabs with least-squares fitted samples (2x finer
#      slices), default search space: what fitting buys at the same bytes and run time.
#   2. target-CT.log: drr-slab choosing each view's spacings for a median of 45 dB and a worst pose
#      of 43 dB within 512 MiB (default search space), with what it predicted and measured.
#   3. register-CT.{md,csv}: registration accuracy with the light field beside Siddon, per CT.
# About 2.5 hours on this machine's 2 cores (times are only worth quoting from a machine doing
# nothing else). Usage: toolchain/validation_report.sh [OUT_DIR [BUILD_DIR]]
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out=${1:-$root/out/validation}
build=${2:-$root/build}
"$root/toolchain/validation_set.sh" "$out" "$build"
cmake --build "$build" --target drr-sweep drr-slab drr-register-bench >/dev/null
cts=(torso blocks detail metal)
cd "$out"
scenes=()
for ct in "${cts[@]}"; do scenes+=(--scene "$ct.json"); done
for ct in "${cts[@]}"; do scenes+=(--scene "${ct}_wide.json"); done
"$build/host_tools/drr-sweep" "${scenes[@]}" --views all --samplings 10/0.75 --types u16 --poses 16 --repeats 3 \
  --reference-step 0.5 --csv sweep.csv --svg sweep.svg --markdown sweep.md > sweep.log
"$build/host_tools/drr-sweep" "${scenes[@]:0:$((2 * ${#cts[@]}))}" --views all --samplings 10/0.75 --types u16 --poses 16 --repeats 5 \
  --reference-step 0.5 --fit-supersample 2 --csv sweep-fit2.csv --svg sweep-fit2.svg --markdown sweep-fit2.md > sweep-fit2.log
for ct in "${cts[@]}"; do
  # The scene with the target in its slab section; its slabs under names of their own.
  sed 's/"loaded": false}/"loaded": false, "target_psnr_db": 45, "target_worst_psnr_db": 43}/; s/-view{view}\.slab/-t-view{view}.slab/' \
    "$ct.json" > "${ct}_target.json"
  status=0
  "$build/host_tools/drr-slab" --scene "${ct}_target.json" > "target-$ct.log" 2> "target-$ct.err" || status=$?
  echo "EXIT $status" >> "target-$ct.log"  # 2: a view cannot reach the target (target-CT.err says how close)
  "$build/host_tools/drr-register-bench" --scene "$ct.json" --trials 20 --raycast-trials 5 --one-view-trials 0 \
    --measures ncc,gc --raycast-measures ncc,gc --optimizers best-neighbour --levels 3 \
    --csv "register-$ct.csv" --markdown "register-$ct.md" > "register-$ct.log" 2>/dev/null
done
echo "validation report in $out: sweep.md, target-*.log, register-*.md"
