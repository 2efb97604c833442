#!/usr/bin/env python3
"""Relative variance of a pixel of examples/04_subsurface, per object: the table of README.md.

    ./variance.py [--dermis BIN] [--stats BIN] [--res 320x180] [--spp 64] [--seeds 11,12]
                  [--shot shot.json] [--out DIR]

Renders the shot twice with two seeds and, over each object's pixels (those whose first-hit
albedo AOV is exactly the object's albedo, eroded by one pixel), prints
sum_c E|A - B|^2 / 4 over sum_c mean_c^2: the variance of the two renders' mean relative to
its square (bench_image_stats' `ref.noise`). More seeds (--seeds 11,12,13,14) average pairs.
"""
import argparse
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dermis", default=os.path.join(ROOT, "build", "bin", "dermis"))
    ap.add_argument("--stats", default=os.path.join(ROOT, "build", "bin", "bench_image_stats"))
    ap.add_argument("--shot", default=os.path.join(HERE, "shot.json"))
    ap.add_argument("--res", default="320x180")
    ap.add_argument("--spp", default="64")
    ap.add_argument("--seeds", default="11,12")
    ap.add_argument("--threads", default="0")
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "subsurface_variance"))
    a = ap.parse_args()
    seeds = [s for s in a.seeds.split(",") if s]
    if len(seeds) < 2 or len(seeds) % 2:
        sys.exit("variance.py: --seeds needs an even number of seeds (pairs), got %s" % a.seeds)
    with open(a.shot) as f:
        shot = json.load(f)
    # The objects' masks: each object's constant albedo (its red channel) in the albedo AOV.
    regions = []
    for o in shot["objects"]:
        m = shot["materials"][o["material"]]
        alb = m.get("albedo")
        red = alb[0] if isinstance(alb, list) else alb
        if not isinstance(red, (int, float)):
            sys.exit("variance.py: object %s: its albedo is not a constant colour" % o["name"])
        regions.append((o.get("name", o["material"]), red))
    os.makedirs(a.out, exist_ok=True)
    paths = []
    for s in seeds:
        pattern = os.path.join(a.out, "seed%s.####.exr" % s)
        subprocess.run([a.dermis, "render", a.shot, "-o", pattern, "--res", a.res, "--spp", a.spp, "--seed", s,
                        "--threads", a.threads, "--quiet", "--no-preview"], check=True)
        paths.append(pattern.replace("####", "%04d" % shot["render"].get("frame_start", 1)))
    sums = {name: 0.0 for name, _ in regions}
    for k in range(0, len(paths), 2):
        cmd = [a.stats, "--ref", paths[k], "--ref2", paths[k + 1], "--mask", paths[k], "--mask-channel", "albedo.R",
               "--erode", "1"]
        for name, red in regions:
            cmd += ["--region", "%s=%r" % (name, red)]
        st = json.loads(subprocess.run(cmd + [paths[k]], check=True, capture_output=True, text=True).stdout)
        for name, _ in regions:
            noise, mean = st["ref"]["noise"][name], st["ref"]["mean"][name]
            sums[name] += sum(noise) / sum(m * m for m in mean)
    pairs = len(paths) // 2
    print("relative variance of a %s-spp pixel at %s, %d seed pair(s) %s:" % (a.spp, a.res, pairs, a.seeds))
    print(" | ".join("%s %.4f" % (name, sums[name] / pairs) for name, _ in regions))


if __name__ == "__main__":
    main()
