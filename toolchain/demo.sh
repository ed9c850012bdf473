#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The main job on the embedded default phantom (a synthetic chest, 256^3 voxels of 2 mm):
# installs what it needs, builds, and renders an AP and a lateral DRR.
# Writes out/chest_ap.tif and out/chest_lateral.tif (32-bit float line integrals) and
# out/chest_ap.png and out/chest_lateral.png (previews, bone bright); then builds the light slab
# of the default scene (host_tools/scenes/default.json: gantry 0, +-5 deg, +-10 mm) as
# out/slab-view0.slab and renders a light-field DRR from it, out/chest_ap_lightfield.png.
# Usage: toolchain/demo.sh
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$root/toolchain/setup.sh"
"$root/toolchain/build.sh" "$root/build"
mkdir -p "$root/out"
render="$root/build/host_tools/drr-render"
"$render" --gantry 0 --repeat 5 -o "$root/out/chest_ap.tif" --preview "$root/out/chest_ap.png"
"$render" --gantry 90 --repeat 5 -o "$root/out/chest_lateral.tif" --preview "$root/out/chest_lateral.png"
"$root/build/host_tools/drr-phantom" -o "$root/out/torso.mha" --compress
scene="$root/host_tools/scenes/default.json"
"$root/build/host_tools/drr-slab" --scene "$scene" --out "$root/out/slab-view{view}.slab" --max-bytes 512MiB
"$render" --scene "$scene" --method lightfield --slab "$root/out/slab-view0.slab" --pose 2,-1,3,4,-5,6 --repeat 20 \
  -o "$root/out/chest_ap_lightfield.tif" --preview "$root/out/chest_ap_lightfield.png"
echo "demo: open out/chest_ap.png, out/chest_lateral.png and out/chest_ap_lightfield.png; the CT is out/torso.mha"
