#!/usr/bin/env python3
"""OpenSubdiv's regression shapes through Dermis, for measurement (nothing is committed).

    osd_regression_shapes.py OPENSUBDIV_CHECKOUT OUT_DIR [--render DERMIS_BINARY] [--level N]

Extracts each regression/shapes/*.h of an OpenSubdiv checkout (one C++ string holding an
OBJ cage with `t` tags) into OUT_DIR/<shape>.obj. With --render, writes a small shot per
shape (scheme from the name's prefix: catmark_, loop_, bilinear_; `subdiv` at --level,
default 3) and runs `dermis render` on it, then prints each failure and the count that
render. The OBJ folder also feeds the suite's OpenSubdivRegressionShapes test:

    DERMIS_OSD_SHAPES=OUT_DIR build/bin/subdiv_test --gtest_filter='OpenSubdivRegression*'
"""
import argparse
import ast
import glob
import json
import math
import os
import re
import subprocess
import sys
import time


def extract(checkout, out):
    os.makedirs(out, exist_ok=True)
    names = []
    for h in sorted(glob.glob(os.path.join(checkout, "regression", "shapes", "*.h"))):
        name = os.path.basename(h)[:-2]
        m = re.search(r"static const std::string\s+\w+\s*=\s*(.*?);\s*$", open(h).read(), re.S)
        if not m:
            continue  # all.h: the list of includes
        parts = re.findall(r'"((?:[^"\\]|\\.)*)"', m.group(1))
        with open(os.path.join(out, name + ".obj"), "w") as f:
            f.write("".join(ast.literal_eval('"' + p + '"') for p in parts))
        names.append(name)
    return names


def shot(obj, name, level):
    scheme = {"catmark": "catmull-clark", "loop": "loop", "bilinear": "bilinear"}[name.split("_")[0]]
    pts = [list(map(float, l.split()[1:4])) for l in open(obj) if l.startswith("v ")]
    lo = [min(p[i] for p in pts) for i in range(3)]
    hi = [max(p[i] for p in pts) for i in range(3)]
    c = [(lo[i] + hi[i]) / 2 for i in range(3)]
    r = max(1e-3, math.dist(lo, hi) / 2)
    return {"version": 1, "render": {"resolution": [96, 72], "spp": 2},
            "camera": {"fov": 40, "look_at": {"eye": [c[0] + 1.2 * r, c[1] + 2.2 * r, c[2] + 2.6 * r], "target": c}},
            "lights": [{"type": "distant", "direction": [-0.3, -1, -0.5], "intensity": 3}],
            "materials": {"clay": {"albedo": 0.6}},
            "objects": [{"name": name, "mesh": os.path.abspath(obj), "material": "clay",
                         "subdiv": {"scheme": scheme, "level": level}}]}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("checkout")
    ap.add_argument("out")
    ap.add_argument("--render", metavar="DERMIS")
    ap.add_argument("--level", type=int, default=3)
    a = ap.parse_args()
    names = extract(a.checkout, a.out)
    print(f"{len(names)} shapes written to {a.out}")
    if not a.render:
        return 0
    renders = os.path.join(a.out, "render")
    os.makedirs(renders, exist_ok=True)
    ok, failed, start = 0, [], time.time()
    for name in names:
        path = os.path.join(renders, name + ".json")
        with open(path, "w") as f:
            json.dump(shot(os.path.join(a.out, name + ".obj"), name, a.level), f)
        p = subprocess.run([a.render, "render", path, "-o", os.path.join(renders, name + ".####.exr"), "--quiet"],
                           capture_output=True, text=True, stdin=subprocess.DEVNULL)
        if p.returncode == 0:
            ok += 1
        else:
            failed.append(name)
            print(f"exit {p.returncode} {name}: {p.stderr.strip().splitlines()[0] if p.stderr.strip() else ''}")
    print(f"{ok} of {len(names)} shapes render at level {a.level} ({time.time() - start:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
