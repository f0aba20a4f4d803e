#!/usr/bin/env python3
"""Long-stretch cases for the deformation's triangle regularisers, measured over a weight sweep.

Each case deforms a built-in template toward a guide that asks for a large stretch (a leg or a
sleeve 2.5x longer, a hem 2x wider, a tube twice as long, a T-shirt becoming a dress) and reports,
per value of the swept weight, the triangle health of the result (p01 and minimum angle, folded
edges) and its fit to the guide (two-sided Chamfer in the shared frame, front silhouette IoU), as
printed by `garmentgen compare`.

  tools/stretch_sweep.py build/bin/garmentgen --out /tmp/sweep --weight conf --values 0,0.3,1,3

Guides are the templates themselves with their vertices moved (same topology), except
`tshirt-to-dress`, whose guide is the dress template (another mesh, other proportions).
Pure Python; no third-party modules.
"""
import argparse
import json
import os
import subprocess
import sys


def read_obj_vertices(path):
    lines = open(path).read().splitlines()
    verts = [tuple(map(float, l.split()[1:4])) for l in lines if l.startswith("v ")]
    return lines, verts


def write_obj_with(lines, verts, path):
    it = iter(verts)
    out = []
    for l in lines:
        if l.startswith("v "):
            x, y, z = next(it)
            out.append(f"v {x:.7f} {y:.7f} {z:.7f}")
        elif l.startswith("mtllib") or l.startswith("usemtl"):
            continue
        else:
            out.append(l)
    open(path, "w").write("\n".join(out) + "\n")


def stretch_legs(verts, factor):
    # Below the crotch (40% of the height from the top), y is stretched by `factor` downwards.
    top = max(v[1] for v in verts)
    low = min(v[1] for v in verts)
    crotch = top - 0.4 * (top - low)
    return [(x, y if y >= crotch else crotch - factor * (crotch - y), z) for x, y, z in verts]


def stretch_sleeves(verts, factor):
    # Beyond the shoulder (|x| past 45% of the half width) x is stretched away from the body.
    half = max(abs(v[0]) for v in verts)
    shoulder = 0.45 * half
    out = []
    for x, y, z in verts:
        ax = abs(x)
        if ax > shoulder:
            ax = shoulder + factor * (ax - shoulder)
        out.append((ax if x >= 0 else -ax, y, z))
    return out


def widen_hem(verts, factor):
    # x and z scaled from 1 at the top to `factor` at the hem, linearly in height.
    top = max(v[1] for v in verts)
    low = min(v[1] for v in verts)
    out = []
    for x, y, z in verts:
        s = 1.0 + (factor - 1.0) * (top - y) / (top - low)
        out.append((s * x, y, s * z))
    return out


def lengthen(verts, factor):
    # The whole garment below its top 30% stretched in y (a tube twice as long).
    top = max(v[1] for v in verts)
    low = min(v[1] for v in verts)
    cut = top - 0.3 * (top - low)
    return [(x, y if y >= cut else cut - factor * (cut - y), z) for x, y, z in verts]


CASES = {
    "legs-2.5x": ("trousers", lambda v: stretch_legs(v, 2.5)),
    "sleeves-2.5x": ("tshirt", lambda v: stretch_sleeves(v, 2.5)),
    "hem-2x": ("skirt", lambda v: widen_hem(v, 2.0)),
    "tube-2x": ("tank-top", lambda v: lengthen(v, 2.0)),
    "tshirt-to-dress": ("tshirt", None),
}


def run(cmd, quiet=True):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"stretch_sweep: {' '.join(cmd)} failed ({r.returncode}): {r.stderr.strip()}")
    return r.stdout


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("garmentgen")
    ap.add_argument("--out", required=True)
    ap.add_argument("--weight", default="conf")
    ap.add_argument("--values", default="0,0.3,1,3")
    ap.add_argument("--iterations", type=int, default=400)
    ap.add_argument("--cases", default=",".join(CASES))
    ap.add_argument("--extra", default="", help="more deform options, space separated")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    g = a.garmentgen
    rows = []
    for case in a.cases.split(","):
        templ_name, fn = CASES[case]
        templ = os.path.join(a.out, f"{templ_name}.obj")
        if not os.path.exists(templ):
            run([g, "--quiet", "shape", templ_name, "--out", templ])
        guide = os.path.join(a.out, f"{case}.guide.obj")
        if fn is None:
            run([g, "--quiet", "shape", "dress", "--out", guide])
        else:
            lines, verts = read_obj_vertices(templ)
            write_obj_with(lines, fn(verts), guide)
        base = json.loads(run([g, "inspect", "--json", templ]))
        for value in a.values.split(","):
            out = os.path.join(a.out, f"{case}.{a.weight}={value}")
            run([g, "--quiet", "deform", "--template", templ, "--guide", guide, "--out", out,
                 "--iterations", str(a.iterations), "--weight", f"{a.weight}={value}"] +
                a.extra.split())
            c = json.loads(run([g, "compare", "--json", os.path.join(out, "garment.obj"), guide,
                                "--template", templ]))
            row = {"case": case, "weight": a.weight, "value": float(value),
                   "template_p01": base["angle_p01_deg"], "p01": c["angle_p01_deg"],
                   "min_angle": c["min_angle_deg"], "folded": c["folded_edge_fraction"],
                   "chamfer": c["chamfer"]["result"]["mean"],
                   "chamfer_template": c["chamfer"]["template"]["mean"], "iou": c["iou"],
                   "openings": c["result_openings"]}
            rows.append(row)
            print(f"{case:16s} {a.weight}={value:5s} p01 {row['p01']:5.1f} (template "
                  f"{row['template_p01']:.1f})  min {row['min_angle']:5.1f}  folded "
                  f"{100 * row['folded']:.2f}%  chamfer {row['chamfer']:.4f} "
                  f"(template {row['chamfer_template']:.4f})  IoU {row['iou']:.3f}", flush=True)
    json.dump(rows, open(os.path.join(a.out, "sweep.json"), "w"), indent=1)


if __name__ == "__main__":
    main()
