#!/usr/bin/env bash
# The main job on the embedded default phantom (a synthetic chest, 256^3 voxels of 2 mm):
# installs what it needs, builds, and renders an AP and a lateral DRR.
# Writes out/chest_ap.tif and out/chest_lateral.tif (32-bit float line integrals) and
# out/chest_ap.png and out/chest_lateral.png (previews, bone bright). Usage: toolchain/demo.sh
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$root/toolchain/setup.sh"
"$root/toolchain/build.sh" "$root/build"
mkdir -p "$root/out"
render="$root/build/host_tools/drr-render"
"$render" --gantry 0 --repeat 5 -o "$root/out/chest_ap.tif" --preview "$root/out/chest_ap.png"
"$render" --gantry 90 --repeat 5 -o "$root/out/chest_lateral.tif" --preview "$root/out/chest_lateral.png"
"$root/build/host_tools/drr-phantom" -o "$root/out/torso.mha" --compress
echo "demo: open out/chest_ap.png and out/chest_lateral.png; the CT is out/torso.mha"
