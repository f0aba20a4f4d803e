#!/usr/bin/env bash
# Side-by-side timing of two garmentgen binaries on the example pictures (docs/PERFORMANCE.md,
# "generate end to end"): per case the first binary, then the second, each with /usr/bin/time
# (wall, user, sys) and the load average before and after, then `compare` against its guide.
#   tools/generate_side_by_side.sh BASELINE_BIN NEW_BIN OUT_DIR [kinds...]
# kinds: tshirt longsleeve dress (default all three); "tshirt_43k" uses the T-shirt template at
# edge 0.0066 m (about 43K faces) written by the new binary's `shape` command.
set -euo pipefail
base=$1 new=$2 out=$3
shift 3
kinds=("$@")
[ ${#kinds[@]} -eq 0 ] && kinds=(tshirt longsleeve dress)
mkdir -p "$out"
for kind in "${kinds[@]}"; do
  pic=${kind%_43k} template=auto
  if [ "$kind" != "$pic" ]; then
    [ -f "$out/tshirt_43k.obj" ] || "$new" shape tshirt --edge-length 0.0066 --out "$out/tshirt_43k.obj"
    template=$out/tshirt_43k.obj
  fi
  [ -f "$out/$pic.png" ] || "$new" example-image "$pic" --out "$out/$pic.png"
  for who in base new; do
    bin=$base
    [ $who = new ] && bin=$new
    dir=$out/${who}_$kind
    rm -rf "$dir"
    l0=$(cut -d' ' -f1 /proc/loadavg)
    /usr/bin/time -f "%e %U %S" -o "$dir.time" "$bin" generate --image "$out/$pic.png" --template "$template" \
      --out "$dir" --quiet
    l1=$(cut -d' ' -f1 /proc/loadavg)
    echo "$who $kind wall/user/sys $(cat "$dir.time") load $l0 $l1" | tee -a "$out/times.txt"
    "$new" compare "$dir/garment.obj" "$dir/guide.obj" --json > "$dir.compare.json" || true
  done
done
