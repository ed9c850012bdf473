#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The validation set of issue 18 (light-field accuracy on CTs unlike our own chest): writes the
# phantoms blocks.mha, detail.mha and metal.mha (drr-phantom --kind blocks, detail, metal, at
# their default grids, zlib-compressed) into OUT_DIR and copies the scene files of
# host_tools/scenes/validation beside them, since a scene's relative ct.file starts at the
# scene's own folder (torso.json needs no file: "" is the embedded default chest). Then e.g.
#   build/host_tools/drr-render --scene OUT_DIR/metal.json --view 2 -o metal_oblique.tif
#   build/host_tools/drr-slab --scene OUT_DIR/blocks_wide.json --plan
# The phantoms are seeded (metal's noise: seed 1, 20 HU), so the same build writes the same
# bytes; SHA256SUMS lists them. Builds drr-phantom in BUILD_DIR first (configuring it with
# toolchain/build.sh if it is not yet).
# Usage: toolchain/validation_set.sh [OUT_DIR [BUILD_DIR]]   (default: out/validation, build)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out=${1:-$root/out/validation}
build=${2:-$root/build}
if [[ -f $build/CMakeCache.txt ]]; then
  cmake --build "$build" --target drr-phantom >/dev/null
else
  "$root/toolchain/build.sh" "$build"
fi
mkdir -p "$out"
for kind in blocks detail metal; do
  "$build/host_tools/drr-phantom" --kind "$kind" --compress -o "$out/$kind.mha"
done
cp "$root"/host_tools/scenes/validation/*.json "$out/"
(cd "$out" && sha256sum blocks.mha detail.mha metal.mha > SHA256SUMS)
echo "validation set: $(ls "$out"/*.json | wc -l) scenes and 3 CTs in $out"
