#!/usr/bin/env bash
# Renders the moving-skin example with the shutter closed and open and puts the two PNG
# previews side by side in out/moving_skin/side_by_side.png (oiiotool from openimageio-tools).
# Extra arguments go to both renders, e.g. --res 320x180 --spp 32.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$here/../.."
"$root/build/bin/dermis" render "$here/shot_no_blur.json" "$@"
"$root/build/bin/dermis" render "$here/shot.json" "$@"
oiiotool "$root/out/moving_skin/still.0002.png" "$root/out/moving_skin/moving_skin.0002.png" --mosaic 2x1 \
  -o "$root/out/moving_skin/side_by_side.png"
echo "wrote $root/out/moving_skin/side_by_side.png (left: shutter closed, right: half-frame shutter)"
