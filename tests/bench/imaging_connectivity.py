#!/usr/bin/python3
# Connectivity study (not a test): generated scans with known truth, counted by fragscan with
# 8-connectivity, 4-connectivity and 8-connectivity + --split.
#   (a) "corners": pairs of rectangles (6-14 px sides) meeting at one corner pixel;
#   (b) "bars": straight fragments 1-3 px wide, 30-80 px long, at uniformly random angles;
#   (c) "clusters": single fragments that are unions of 3-7 overlapping discs (radius 2.5-6 px,
#       each centre 1.0-1.6 radii from an earlier one): necks between lobes, as the bonded
#       particles of a simulated fragment seen by the virtual scanner, or a knobbly fragment.
# 8-bit, background 25, fragments 220 grey levels, Gaussian blur and noise as listed.
# Usage: tests/bench/imaging_connectivity.py build/imaging/fragscan [SEED]
# Needs /usr/bin/python3 with numpy, scipy and Pillow (python3-skimage brings them).
import math, os, re, subprocess, sys, tempfile
import numpy as np
from PIL import Image
from scipy import ndimage

fragscan, seed = sys.argv[1], int(sys.argv[2]) if len(sys.argv) > 2 else 1
W, H = 2000, 1500


def scenes(rng):
    corners = np.zeros((H, W), bool)
    n_c = 0
    for gy in range(40, H - 40, 60):
        for gx in range(40, W - 40, 60):
            a, b = rng.integers(6, 15, 2)
            c, d = rng.integers(6, 15, 2)
            if rng.random() < 0.5:
                corners[gy:gy + b, gx:gx + a] = True
                corners[gy + b:gy + b + d, gx + a:gx + a + c] = True
            else:
                corners[gy + d:gy + d + b, gx:gx + a] = True
                corners[gy:gy + d, gx + a:gx + a + c] = True
            n_c += 2
    bars = np.zeros((H, W), bool)
    n_b = 0
    yy, xx = np.mgrid[0:H, 0:W]
    for gy in range(60, H - 60, 110):
        for gx in range(60, W - 60, 110):
            th, L, w = rng.uniform(0, math.pi), rng.uniform(30, 80), rng.uniform(1.0, 3.0)
            ux, uy = math.cos(th), math.sin(th)
            sl = (slice(gy - 45, gy + 46), slice(gx - 45, gx + 46))
            dx, dy = xx[sl] - gx, yy[sl] - gy
            bars[sl] |= (np.abs(dx * ux + dy * uy) <= L / 2) & (np.abs(-dx * uy + dy * ux) <= w / 2)
            n_b += 1
    clusters = np.zeros((H, W), bool)
    n_k = 0
    for gy in range(50, H - 50, 80):
        for gx in range(50, W - 50, 80):
            r = rng.uniform(2.5, 6.0)
            cs = [(0.0, 0.0)]
            for _ in range(rng.integers(2, 7)):
                px, py = cs[rng.integers(len(cs))]
                a, d = rng.uniform(0, 2 * math.pi), rng.uniform(1.0, 1.6) * r
                cs.append((px + d * math.cos(a), py + d * math.sin(a)))
            sl = (slice(gy - 38, gy + 39), slice(gx - 38, gx + 39))
            dx, dy = xx[sl] - gx, yy[sl] - gy
            for cx, cy in cs:
                clusters[sl] |= (dx - cx) ** 2 + (dy - cy) ** 2 <= r * r
            n_k += 1
    return [("corners", corners, n_c), ("bars", bars, n_b), ("clusters", clusters, n_k)]


def count(path, args, tmp):
    out = subprocess.run([fragscan, path, "--sample-mass", "1", "--csv", os.path.join(tmp, "t.csv")] + args,
                         capture_output=True, text=True).stderr
    return int(re.search(r"(\d+) fragments \(", out).group(1))


rng = np.random.default_rng(seed)
sc = scenes(rng)
print(f"{'blur':>5} {'noise':>6} {'scene':>8} {'truth':>6} {'8-conn':>7} {'4-conn':>7} {'8+split':>8}")
with tempfile.TemporaryDirectory() as tmp:
    for blur in (0, 0.5, 0.8, 1.2):
        for noise in (0, 0.02):
            nrng = np.random.default_rng(seed + 1000)
            for name, mask, n in sc:
                f = ndimage.gaussian_filter(mask.astype(float), blur) if blur > 0 else mask.astype(float)
                img = np.clip(np.round(25 + 195 * f + nrng.normal(0, noise * 255, f.shape)), 0, 255)
                path = os.path.join(tmp, name + ".png")
                Image.fromarray(img.astype(np.uint8)).save(path, dpi=(600, 600))
                r = [count(path, a, tmp) for a in (["--connectivity", "8"], ["--connectivity", "4"], ["--split"])]
                print(f"{blur:>5} {noise:>6} {name:>8} {n:>6} {r[0]:>7} {r[1]:>7} {r[2]:>8}", flush=True)
