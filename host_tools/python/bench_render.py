#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Time of a DRR rendered from Python beside the C call's, on the default phantom.

The default phantom (the embedded synthetic chest, 256^3 int16 HU at 2 mm: drr.phantom_ct() here,
drr-render without --ct there) is rendered with
Siddon at 512^2 (SAD 1000, SID 1500, 400 mm detector, gantry 0, the README's pose): in rounds,
drr-render --repeat N times the C call (drr_render through the tools' Session, median of N), then
this process times Context.render N times into a given array and N times into new arrays (median
of each). The rounds alternate so that a busy spell of a shared machine falls on both. Also checks
that the images are bitwise those of drr-render. Prints the medians and their ratios.

Usage: /usr/bin/python3 host_tools/python/bench_render.py [--build BUILD] [--repeat 21] [--rounds 5]
"""
import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np


def median_ms(call, repeat):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        call()
        times.append((time.perf_counter() - start) * 1e3)
    return statistics.median(times)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--build", default="build", help="the build folder (host_tools/ and python/ in it)")
    parser.add_argument("--repeat", type=int, default=21, help="renders per measurement")
    parser.add_argument("--rounds", type=int, default=5, help="measurements of each, alternating")
    parser.add_argument("--threads", type=int, default=2)
    o = parser.parse_args()
    sys.path.insert(0, os.path.join(o.build, "python"))
    import drr

    tools = os.path.join(o.build, "host_tools")
    cols = rows = 512
    pixel = 400.0 / 512
    pose = drr.Pose(1.0, 0.0, -0.5, 2.0, 0.0, 1.5)
    with tempfile.TemporaryDirectory() as work:
        tiff_path = os.path.join(work, "c.tif")
        ctx = drr.Context(threads=o.threads, max_cols=cols, max_rows=rows, features=drr.FEATURE_SIDDON)
        ctx.set_ct(drr.phantom_ct())  # the isocentre at the box centre, as drr-render's
        ctx.set_view(0, drr.view_from_gantry(1000.0, 1500.0, 0.0, cols, rows, pixel))
        out = np.empty((rows, cols), np.float32)
        command = [os.path.join(tools, "drr-render"), "--size", f"{cols}x{rows}", "--pixel",
                   repr(pixel), "--pose", ",".join(map(repr, pose)), "--threads", str(o.threads), "--repeat",
                   str(o.repeat), "-o", tiff_path]
        c_ms, given_ms, new_ms = [], [], []
        for _ in range(o.rounds):
            printed = subprocess.run(command, check=True, capture_output=True, text=True).stdout
            c_ms.append(float(re.search(r"([0-9.]+) ms per DRR", printed).group(1)))
            given_ms.append(median_ms(lambda: ctx.render(0, pose, out=out), o.repeat))
            new_ms.append(median_ms(lambda: ctx.render(0, pose), o.repeat))
        try:
            import tifffile

            same = "bitwise equal" if tifffile.imread(tiff_path).tobytes() == out.tobytes() else "DIFFERENT"
        except ImportError:
            same = "not compared (no tifffile)"
    c, given, new = (statistics.median(v) for v in (c_ms, given_ms, new_ms))
    cpu = next((line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo") if line.startswith("model name")), "?")
    print(f"{cpu}, {os.cpu_count()} cores")
    print(f"Siddon DRR {cols}x{rows} of the default phantom, {o.threads} threads, median of {o.repeat} renders, "
          f"{o.rounds} alternating rounds (per-round medians in brackets)")
    print(f"  C (drr-render --repeat):        {c:7.2f} ms  {[round(v, 2) for v in c_ms]}")
    print(f"  Python, into a given array:     {given:7.2f} ms  {[round(v, 2) for v in given_ms]}  ratio {given / c:.3f}")
    print(f"  Python, into a new array:       {new:7.2f} ms  {[round(v, 2) for v in new_ms]}  ratio {new / c:.3f}")
    print(f"  image: {same} to drr-render's")


if __name__ == "__main__":
    main()
