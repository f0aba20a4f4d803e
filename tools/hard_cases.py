#!/usr/bin/env python3
"""Hard-case product pictures, run through `garmentgen generate`, measured.

Draws product-photo-like pictures of garments that are hard for the classical pipeline (stripes
of the background's colour, white on white, low contrast, cast shadows, a grey gradient backdrop,
a chest print with lettering, fabric folds), runs `generate` on each with a template of the
matching kind, and prints one table row per run:

  mask IoU       the segmentation against the drawn outline
  result IoU     the result's silhouette against the mask (report.json fit.silhouette_iou)
  p01 / folds    the result's 1st-percentile minimum angle and share of folded edges
  print front / back
                 share of garment pixels in print colours on the front and back views of the
                 textured result (`garmentgen evaluate`, azimuth 0 and 180, elevation 0): the
                 front keeps its print; a back above ~0.2 % carries a copy of it

Needs python3-opencv. For measurement, not run by the tests.

  tools/hard_cases.py build/bin/garmentgen --out DIR [--template-tshirt FILE] [--only NAME,...]
"""
import argparse
import json
import os
import subprocess
import sys

import cv2
import numpy as np

W, H = 640, 800


def tshirt(w, h, m=0.0):
    """T-shirt outline, image coordinates; m widens the body (0 = a regular fit)."""
    pts = [(0.38, 0.10), (0.45, 0.14), (0.55, 0.14), (0.62, 0.10), (0.80, 0.17), (0.93, 0.36),
           (0.80, 0.42), (0.74 + m, 0.34), (0.75 + m, 0.92), (0.25 - m, 0.92), (0.26 - m, 0.34),
           (0.20, 0.42), (0.07, 0.36), (0.20, 0.17)]
    return np.array([(x * w, y * h) for x, y in pts], np.int32)


def tank(w, h):
    pts = [(0.33, 0.06), (0.39, 0.06), (0.44, 0.22), (0.56, 0.22), (0.61, 0.06), (0.67, 0.06),
           (0.70, 0.30), (0.74, 0.38), (0.76, 0.94), (0.24, 0.94), (0.26, 0.38), (0.30, 0.30)]
    return np.array([(x * w, y * h) for x, y in pts], np.int32)


def dress(w, h):
    pts = [(0.40, 0.04), (0.46, 0.08), (0.54, 0.08), (0.60, 0.04), (0.75, 0.10), (0.86, 0.24),
           (0.76, 0.29), (0.68, 0.22), (0.65, 0.44), (0.84, 0.96), (0.16, 0.96), (0.35, 0.44),
           (0.32, 0.22), (0.24, 0.29), (0.14, 0.24), (0.25, 0.10)]
    return np.array([(x * w, y * h) for x, y in pts], np.int32)


def compose(background, fabric, poly):
    alpha = np.zeros((H, W), np.uint8)
    cv2.fillPoly(alpha, [poly], 255, cv2.LINE_AA)
    a = (alpha.astype(np.float32) / 255.0)[..., None]
    out = a * fabric.astype(np.float32) + (1 - a) * background.astype(np.float32)
    truth = np.zeros((H, W), np.uint8)
    cv2.fillPoly(truth, [poly], 255)
    return np.clip(out, 0, 255).astype(np.uint8), truth


def plain(bgr):
    return np.full((H, W, 3), bgr, np.uint8)


def stripes(period, dark, light=(255, 255, 255), colour=(90, 40, 25)):
    f = plain(light)
    for y in range(0, H, period):
        f[y:y + dark] = colour
    return f


def folds(fabric, strength=22):
    """Soft vertical folds: a product photo's shading."""
    x = np.arange(W, dtype=np.float32)
    y = np.arange(H, dtype=np.float32)[:, None]
    s = strength * (np.sin(x / 23.0 + 0.3 * np.sin(y / 41.0)) * 0.6 + np.sin(x / 57.0 + y / 90.0) * 0.4)
    return np.clip(fabric.astype(np.float32) + s[..., None], 0, 255).astype(np.uint8)


def chest_print(fabric):
    """Red lettering and a yellow star on the wearer's left chest (the image's right)."""
    f = fabric.copy()
    cv2.putText(f, "GG 26", (int(0.52 * W), int(0.33 * H)), cv2.FONT_HERSHEY_DUPLEX, 1.3,
                (30, 20, 210), 4, cv2.LINE_AA)
    c = (int(0.62 * W), int(0.42 * H))
    star = [(c[0] + 34 * np.cos(np.pi / 2 + k * 4 * np.pi / 5), c[1] - 34 * np.sin(np.pi / 2 + k * 4 * np.pi / 5))
            for k in range(5)]
    cv2.fillPoly(f, [np.array(star, np.int32)], (20, 200, 240), cv2.LINE_AA)
    return f


def gradient_bg(top, bottom):
    t = np.linspace(0, 1, H, dtype=np.float32)[:, None, None]
    return (np.array(top, np.float32) * (1 - t) + np.array(bottom, np.float32) * t).repeat(W, 1).astype(np.uint8)


def shadow(img, poly, dx=18, dy=14, depth=40):
    m = np.zeros((H, W), np.uint8)
    cv2.fillPoly(m, [poly + np.array([dx, dy], np.int32)], 255)
    m = cv2.GaussianBlur(m, (0, 0), 12).astype(np.float32) / 255.0
    return np.clip(img.astype(np.float32) - depth * m[..., None], 0, 255).astype(np.uint8)


def noisy_jpeg(img, path, quality=85, sigma=2.0, seed=1):
    rng = np.random.default_rng(seed)
    n = img.astype(np.float32) + rng.normal(0, sigma, img.shape)
    cv2.imwrite(path, np.clip(n, 0, 255).astype(np.uint8), [cv2.IMWRITE_JPEG_QUALITY, quality])


def cases():
    white = plain((255, 255, 255))
    ts, tk, dr = tshirt(W, H), tank(W, H), dress(W, H)
    out = []

    def add(name, kind, poly, background, fabric, shadowed=False):
        img, truth = compose(background, fabric, poly)
        if shadowed:
            img = shadow(img, poly)
            img, _ = compose(img, fabric, poly)
        out.append((name, kind, img, truth))

    add("stripes_navy_white", "tshirt", ts, white, stripes(26, 13))
    add("stripes_fine", "tank", tk, white, stripes(14, 6))
    add("white_on_white_print", "tshirt", ts, plain((250, 250, 250)),
        folds(chest_print(plain((243, 244, 245))), 6))
    add("light_grey", "dress", dr, white, folds(plain((226, 226, 226)), 4))
    add("cast_shadow", "tshirt", tshirt(W, H, 0.03), white, folds(plain((160, 90, 40)), 14), shadowed=True)
    add("grey_gradient_backdrop", "tank", tk, gradient_bg((235, 235, 235), (170, 170, 170)),
        folds(plain((128, 128, 130)), 10))
    add("print_lettering", "tshirt", ts, plain((246, 246, 246)), folds(chest_print(plain((70, 120, 60))), 12))
    add("print_on_dress", "dress", dr, white, folds(chest_print(plain((140, 60, 120))), 10))
    return out


def print_share(png, garment_mask=None):
    """Share of non-white pixels in print colours (saturated red or yellow)."""
    img = cv2.imread(png)
    hsv = cv2.cvtColor(img, cv2.COLOR_BGR2HSV)
    h, s, v = hsv[..., 0].astype(int), hsv[..., 1].astype(int), hsv[..., 2].astype(int)
    garment = (img.min(axis=2) < 250)
    red = ((h < 8) | (h > 170)) & (s > 120) & (v > 80)
    yellow = (h > 18) & (h < 35) & (s > 120) & (v > 120)
    n = max(1, int(garment.sum()))
    return float(((red | yellow) & garment).sum()) / n


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("garmentgen")
    ap.add_argument("--out", required=True)
    ap.add_argument("--template-tshirt", default="tshirt", help="template for T-shirt pictures")
    ap.add_argument("--only", default="")
    ap.add_argument("--extra", default="", help="extra generate arguments, space separated")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    templates = {"tshirt": a.template_tshirt, "tank": "tank-top", "dress": "dress"}
    only = set(filter(None, a.only.split(",")))
    print("| picture | template | mask (confidence) | mask IoU | result IoU | p01 angle | folded edges | "
          "self-int. | print front / back | s |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for name, kind, img, truth in cases():
        if only and name not in only:
            continue
        pic = os.path.join(a.out, name + ".jpg")
        noisy_jpeg(img, pic)
        res = os.path.join(a.out, name)
        tmpl = templates[kind]
        cmd = [a.garmentgen, "generate", "--image", pic, "--template", tmpl, "--out", res, "--quiet"]
        cmd += a.extra.split()
        p = subprocess.run(cmd, capture_output=True, text=True)
        if p.returncode != 0:
            print(f"| {name} | {os.path.basename(tmpl)} | failed: {p.stderr.strip()} |")
            continue
        r = json.load(open(os.path.join(res, "report.json")))
        mask = cv2.imread(os.path.join(res, "mask.png"), cv2.IMREAD_GRAYSCALE)
        if mask.shape != truth.shape:
            mask = cv2.resize(mask, (truth.shape[1], truth.shape[0]), interpolation=cv2.INTER_NEAREST)
        mi = float(((mask > 127) & (truth > 127)).sum()) / max(1, int(((mask > 127) | (truth > 127)).sum()))
        o = r["output"]
        ev = os.path.join(res, "evaluation")
        subprocess.run([a.garmentgen, "evaluate", "--result", res, "--out", ev, "--json"],
                       capture_output=True, text=True, check=True)
        views = json.load(open(os.path.join(ev, "metrics.json")))["views"]
        idx = {(round(v["azimuth_deg"]), round(v["elevation_deg"])): v["index"] for v in views}
        front = print_share(os.path.join(ev, "views", f"result_{idx[(0, 0)]:02d}.png"))
        back = print_share(os.path.join(ev, "views", f"result_{idx[(180, 0)]:02d}.png"))
        secs = sum(r["stage_timings_s"].values())
        print(f"| {name} | {os.path.basename(tmpl)} | {r['mask_method']} ({r['mask_confidence']:.2f}) | {mi:.3f} | "
              f"{r['fit']['silhouette_iou']:.3f} | {o['angle_p01_deg']:.1f}° | {100 * o['folded_edge_fraction']:.2f}% | "
              f"{o['self_intersections']} | {100 * front:.2f}% / {100 * back:.2f}% | {secs:.0f} |")
        sys.stdout.flush()


if __name__ == "__main__":
    main()
