#!/usr/bin/env bash
# The demo: built-in example data through the pipeline. A procedural T-shirt template is deformed
# toward a coarse watertight guide of a long flared tunic, then inspected and compared with the guide.
set -euo pipefail
cli=$1
out=$2
mkdir -p "$out"
"$cli" shape tshirt --edge-length 0.0188 --out "$out/template.obj"
"$cli" shape tunic-guide --out "$out/guide.obj"
"$cli" deform --template "$out/template.obj" --guide "$out/guide.obj" --out "$out/deform"
"$cli" inspect "$out/deform/garment.obj" > "$out/inspect.txt"
"$cli" compare "$out/deform/garment.obj" "$out/guide.obj" --template "$out/template.obj" \
  > "$out/compare.txt" || true
cat "$out/inspect.txt"
echo
echo "garmentgen demo results in $out/:"
echo "  template.obj, guide.obj    the procedural template and guide"
echo "  deform/garment.obj         the deformed garment (template layout, guide frame)"
echo "  deform/report.json         topology, quality, losses, timings, configuration"
echo "  deform/loss.svg            loss curves"
[ -d "$out/deform/renders" ] && echo "  deform/renders/            before/after contact sheets"
echo "  inspect.txt, compare.txt   summaries"
