#!/bin/bash
# ctest `blender_import` (label blender): generate writes a garment from a drawn picture and
# Blender imports its OBJ and GLB as a user would (tools/blender_import_check.py): object
# "garment", upright and standing on the ground in metres, smooth shaded from the file's normals,
# an image texture, and as many pieces as the welded garment (the GLB after Merge by Distance).
# Usage: blender_import_test.sh GARMENTGEN BLENDER CHECK_SCRIPT
set -euo pipefail
cli=$1 blender=$2 script=$3
d=$(mktemp -d "${TMPDIR:-/tmp}/gg_blender.XXXXXX")
trap 'rm -rf "$d"' EXIT
"$cli" example-image tshirt --height 256 --out "$d/photo.png"
echo '{"mesh_samples": 1000, "guide_samples": 1000, "views": 1, "view_size": 64}' > "$d/fast.json"
"$cli" generate --quiet --image "$d/photo.png" --template tshirt --iterations 40 --texture-size 128 \
  --config "$d/fast.json" --out "$d/out"
pieces=$("$cli" inspect --json "$d/out/garment.obj" | python3 -c 'import json, sys; print(json.load(sys.stdin)["components"])')
for f in garment.obj garment.glb; do
  "$blender" -b --factory-startup --python-exit-code 1 --python "$script" -- "$d/out/$f" --pieces "$pieces" \
    > "$d/blender.log" 2>&1 || { cat "$d/blender.log"; echo "blender_import_test: $f failed"; exit 1; }
  grep '^blender_import_check: {' "$d/blender.log"
done
