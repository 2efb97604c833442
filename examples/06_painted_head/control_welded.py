#!/usr/bin/env python3
"""The control for the seam check of the painted head (README, "Why the joined head | lips
cut is flagged"): writes into OUTDIR two shots of the head with constant albedo and no bump,
one set, that differ only in how the surface is split:

  objects.json  head, ear_l, ear_r and lips as four objects (the example's meshes);
  welded.json   head and lips welded into one mesh (shared vertices: no cut at all).

Render both at the same settings and subtract them: wherever the cut itself changed the
image, the difference shows a line along it. `dermis seams objects.json` measures the cut.

Usage: control_welded.py OUTDIR
  then: dermis render OUTDIR/objects.json --res 320x320 --spp 64
        dermis render OUTDIR/welded.json  --res 320x320 --spp 64
        oiiotool OUTDIR/objects.0001.exr --ch R,G,B OUTDIR/welded.0001.exr --ch R,G,B --sub \
          --blur 3x3 --mulc 60 --addc 0.5 -d uint8 -o OUTDIR/difference.png
"""
import json
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))


def read_obj(path):
    v, vt, vn, f = [], [], [], []
    with open(path) as fh:
        for line in fh:
            s = line.split()
            if not s:
                continue
            if s[0] == "v":
                v.append(tuple(s[1:4]))
            elif s[0] == "vt":
                vt.append(line)
            elif s[0] == "vn":
                vn.append(line)
            elif s[0] == "f":
                f.append(s[1:])
    return v, vt, vn, f


def weld(head, lips, path):
    """One OBJ of both meshes; lips vertices at a head vertex's (printed) position become
    that vertex. make_head.py writes v and vn in pairs, so a vertex's normal shares its index."""
    hv, hvt, hvn, hf = head
    lv, lvt, lvn, lf = lips
    at = {p: i for i, p in enumerate(hv)}
    remap, extra = {}, []
    for i, p in enumerate(lv):
        if p in at:
            remap[i] = at[p]
        else:
            remap[i] = len(hv) + len(extra)
            extra.append(i)
    with open(path, "w") as out:
        out.write("# head and lips of examples/06_painted_head welded into one mesh\n")
        for p in hv + [lv[i] for i in extra]:
            out.write("v %s %s %s\n" % p)
        out.writelines(hvn + [lvn[i] for i in extra])
        out.writelines(hvt + lvt)
        for c in hf:
            out.write("f " + " ".join(c) + "\n")
        for c in lf:
            corners = []
            for x in c:
                a, b, _ = x.split("/")
                m = remap[int(a) - 1] + 1
                corners.append("%d/%d/%d" % (m, int(b) + len(hvt), m))
            out.write("f " + " ".join(corners) + "\n")
    return sum(1 for i in remap if remap[i] < len(hv))


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    out = os.path.abspath(sys.argv[1])
    os.makedirs(out, exist_ok=True)
    shot = json.load(open(os.path.join(HERE, "shot.json")))
    shot.pop("$schema", None)
    for o in shot["objects"]:
        o["mesh"] = os.path.normpath(os.path.join(HERE, o["mesh"]))
    for name in ("skin", "ears", "lips"):
        m = shot["materials"][name]
        m["albedo"] = [0.56, 0.33, 0.25]
        m["bump_scale"] = 0
        # why: a texture path is relative to the shot; these shots live elsewhere.
        m["bump"]["texture"] = os.path.join(HERE, m["bump"]["texture"])
    shot["render"]["output"] = os.path.join(out, "objects.####.exr")
    json.dump(shot, open(os.path.join(out, "objects.json"), "w"), indent=1)

    n = weld(read_obj(os.path.join(HERE, "meshes/head.obj")), read_obj(os.path.join(HERE, "meshes/lips.obj")),
             os.path.join(out, "head_lips_welded.obj"))
    shot["objects"] = [o for o in shot["objects"] if o["name"] != "lips"]
    shot["objects"][0]["mesh"] = os.path.join(out, "head_lips_welded.obj")
    shot["render"]["output"] = os.path.join(out, "welded.####.exr")
    json.dump(shot, open(os.path.join(out, "welded.json"), "w"), indent=1)
    print("wrote %s/objects.json and welded.json (%d lips vertices welded to the head)" % (out, n))


if __name__ == "__main__":
    main()
