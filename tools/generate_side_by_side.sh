#!/usr/bin/env bash
# Side-by-side timing and quality of two garmentgen binaries on the example pictures
# (docs/PERFORMANCE.md, "generate end to end"): per case the first binary, then the second, each
# with /usr/bin/time (wall, user, sys) and the load average before and after, then `compare`
# against its own guide; at the end one table (printed and written to OUT_DIR/summary.md) with
# wall, CPU, speed-ups, iterations, silhouette IoU, Chamfer, openings, p01 and minimum angle.
#   tools/generate_side_by_side.sh BASELINE_BIN NEW_BIN OUT_DIR [kinds...]
# kinds: tshirt longsleeve dress tshirt_43k (default all four). Templates are named, not chosen
# by --template auto, so both binaries deform the same one: tshirt and longsleeve use the tshirt
# template, dress the dress; "tshirt_43k" uses the T-shirt template at edge 0.0066 m (about 43K
# faces) written by the new binary's `shape` command.
set -euo pipefail
[ $# -ge 3 ] || { echo "usage: $0 BASELINE_BIN NEW_BIN OUT_DIR [kinds...]" >&2; exit 2; }
base=$1 new=$2 out=$3
shift 3
kinds=("$@")
[ ${#kinds[@]} -eq 0 ] && kinds=(tshirt longsleeve dress tshirt_43k)
mkdir -p "$out"
: > "$out/runs.txt"
for kind in "${kinds[@]}"; do
  pic=${kind%_43k}
  case $pic in
    tshirt | longsleeve) template=tshirt ;;
    dress) template=dress ;;
    *) echo "$0: unknown kind '$kind'" >&2; exit 2 ;;
  esac
  if [ "$kind" != "$pic" ]; then
    [ -f "$out/tshirt_43k.obj" ] || "$new" shape tshirt --edge-length 0.0066 --out "$out/tshirt_43k.obj" --quiet
    template=$out/tshirt_43k.obj
  fi
  [ -f "$out/$pic.png" ] || "$new" example-image "$pic" --out "$out/$pic.png" --quiet
  for who in base new; do
    bin=$base
    [ $who = new ] && bin=$new
    dir=$out/${who}_$kind
    rm -rf "$dir"
    l0=$(cut -d' ' -f1 /proc/loadavg)
    /usr/bin/time -f "%e %U %S" -o "$dir.time" "$bin" generate --image "$out/$pic.png" --template "$template" \
      --out "$dir" --quiet
    l1=$(cut -d' ' -f1 /proc/loadavg)
    echo "$who $kind $(cat "$dir.time") $l0 $l1" | tee -a "$out/runs.txt"
    "$new" compare "$dir/garment.obj" "$dir/guide.obj" --json > "$dir.compare.json"
  done
done

python3 - "$out" <<'EOF'
import json, os, sys
out = sys.argv[1]
runs = {}
for line in open(os.path.join(out, "runs.txt")):
    who, kind, wall, user, sys_, l0, l1 = line.split()
    runs[(who, kind)] = dict(wall=float(wall), cpu=float(user) + float(sys_), load=f"{l0} → {l1}")
kinds = list(dict.fromkeys(k for _, k in runs))
def report(who, kind):
    r = json.load(open(os.path.join(out, f"{who}_{kind}", "report.json")))
    c = json.load(open(os.path.join(out, f"{who}_{kind}.compare.json")))
    return dict(it=r["iterations_run"], iou=r["fit"]["silhouette_iou"], cd=c["chamfer"]["result"]["mean"],
                op=" ".join(f"{x:.2f}" for x in r.get("opening_ratio_relative", [])),
                p01=c["angle_p01_deg"], amin=c["min_angle_deg"], fold=100 * c["folded_edge_fraction"])
lines = ["| case | baseline wall / CPU | new wall / CPU | wall speed-up | CPU speed-up | load base / new |",
         "| --- | --- | --- | --- | --- | --- |"]
for k in kinds:
    b, n = runs[("base", k)], runs[("new", k)]
    lines.append(f"| {k} | {b['wall']:.1f} s / {b['cpu']:.1f} s | {n['wall']:.1f} s / {n['cpu']:.1f} s | "
                 f"{b['wall'] / n['wall']:.2f}× | {b['cpu'] / n['cpu']:.2f}× | {b['load']} / {n['load']} |")
lines += ["", "| case | iterations | IoU | Chamfer (m) | openings r/r0 | p01 angle | min angle | folded edges |",
          "| --- | --- | --- | --- | --- | --- | --- | --- |"]
for k in kinds:
    b, n = report("base", k), report("new", k)
    lines.append(f"| {k} | {b['it']} → {n['it']} | {b['iou']:.4f} → {n['iou']:.4f} | {b['cd']:.4f} → {n['cd']:.4f} | "
                 f"{b['op']} → {n['op']} | {b['p01']:.1f}° → {n['p01']:.1f}° | {b['amin']:.1f}° → {n['amin']:.1f}° | "
                 f"{b['fold']:.2f}% → {n['fold']:.2f}% |")
text = "\n".join(lines) + "\n"
open(os.path.join(out, "summary.md"), "w").write(text)
print(text, end="")
EOF
