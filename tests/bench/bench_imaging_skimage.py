#!/usr/bin/python3
"""Peer for bench_imaging_peer: scikit-image label + regionprops on the same scan.

usage: bench_imaging_skimage.py SCAN.tif|SCAN.png LEVEL REPS
Prints: <regions> <median seconds incl. decoding> <median seconds label+regionprops only>
Decoding uses tifffile for TIFF and skimage.io (imageio) for PNG; the threshold is one global
LEVEL (no background flattening).
Per region it reads area, centroid and inertia_tensor_eigvals (what fragscan reports).
"""
import statistics
import sys
import time

import tifffile
from skimage import io, measure


def main():
    path, level, reps = sys.argv[1], float(sys.argv[2]), int(sys.argv[3])
    total, core, n = [], [], 0
    for _ in range(reps):
        t0 = time.perf_counter()
        img = io.imread(path) if path.lower().endswith(".png") else tifffile.imread(path)
        t1 = time.perf_counter()
        lab = measure.label(img > level, connectivity=2)
        out = [(p.area, p.centroid, p.inertia_tensor_eigvals) for p in measure.regionprops(lab)]
        t2 = time.perf_counter()
        n = len(out)
        total.append(t2 - t0)
        core.append(t2 - t1)
    print(n, statistics.median(total), statistics.median(core))


if __name__ == "__main__":
    main()
