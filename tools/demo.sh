#!/usr/bin/env bash
# The demo: built-in example data through the pipeline.
#  1. generate: a garment picture drawn by code -> mask -> inflated guide -> automatically chosen
#     template -> deformation -> garment in the picture's frame, with an HTML report;
#  2. deform: a procedural T-shirt template toward a coarse watertight tunic guide, compared with it.
set -euo pipefail
cli=$1
out=$2
mkdir -p "$out"
"$cli" example-image tshirt --out "$out/photo.png"
"$cli" generate --image "$out/photo.png" --template auto --out "$out/generate"
"$cli" shape tshirt --edge-length 0.0188 --out "$out/template.obj"
"$cli" shape tunic-guide --out "$out/guide.obj"
"$cli" deform --template "$out/template.obj" --guide "$out/guide.obj" --out "$out/deform"
"$cli" inspect "$out/generate/garment.obj" > "$out/inspect.txt"
"$cli" compare "$out/deform/garment.obj" "$out/guide.obj" --template "$out/template.obj" \
  > "$out/compare.txt" || true
cat "$out/inspect.txt"
echo
echo "garmentgen demo results in $out/:"
echo "  photo.png                    the example picture (drawn by code)"
echo "  generate/report.html         the generated garment: picture, mask, guide, result, losses, quality"
echo "  generate/garment.obj, .glb   the garment (template layout, picture frame: see report.json image_camera)"
echo "  deform/                      T-shirt template deformed toward guide.obj (renders/, loss.svg, report.json)"
echo "  inspect.txt, compare.txt     summaries"
echo
echo "Try the studio (a local web app: drop a picture, watch it optimise, pull the garment around):"
echo "  $cli serve --workspace $out/studio      # then open http://127.0.0.1:8080/"
