#!/usr/bin/env bash
# Renders the painted head with its meshes in one subsurface set (shot.json) and in three
# (shot_split.json), runs `dermis seams` on both, and writes two side-by-side images
# (oiiotool from openimageio-tools):
#   out/painted_head/sets_side_by_side.png   left: one set, right: head / ears / lips split
#   out/painted_head/seams_side_by_side.png  the two seam overlays (green: seamless, red: visible)
# Extra arguments go to every command, e.g. --res 320x320 --spp 128.
set -uo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$here/../.."
dermis="${DERMIS:-$root/build/bin/dermis}"
out="$root/out/painted_head"
set -e
"$dermis" render "$here/shot.json" "$@"
"$dermis" render "$here/shot_split.json" "$@"
set +e
"$dermis" seams "$here/shot.json" "$@" -o "$out/joined.seams.png"
echo "dermis seams shot.json: exit $? (0: no seam visible)"
"$dermis" seams "$here/shot_split.json" "$@" -o "$out/split.seams.png"
echo "dermis seams shot_split.json: exit $? (3: a seam is visible)"
set -e
oiiotool "$out/joined.0001.png" "$out/split.0001.png" --mosaic 2x1 -o "$out/sets_side_by_side.png"
oiiotool "$out/joined.seams.png" "$out/split.seams.png" --mosaic 2x1 -o "$out/seams_side_by_side.png"
echo "wrote $out/sets_side_by_side.png and $out/seams_side_by_side.png"
