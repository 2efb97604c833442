#!/usr/bin/env python3
"""The control for the seam check of the painted head (README, "Where the joined contrasts
come from"): writes into OUTDIR two shots of the head in one set that differ only in how the
surface is split:

  objects.json  head, ear_l, ear_r and lips as four objects (the example's meshes);
  welded.json   the four welded into one mesh (shared vertices: no cut at all; each face
                keeps its own UVs, so the paint is looked up as before).

Every skin material is made the shot's `skin` (all three are alike but for their names; the
lips' glossier coat is painted in their roughness texture). The textures are kept;
`--constant` replaces the albedo and the coat roughness by constants and drops the bump.

Render both at the same settings and compare them: wherever the cut itself changed the
image, they differ. `dermis seams objects.json` measures the cuts of a surface whose render
is the welded one's.

Usage: control_welded.py OUTDIR [--constant]
  then: dermis render OUTDIR/objects.json --res 320x320 --spp 128
        dermis render OUTDIR/welded.json  --res 320x320 --spp 128
        idiff OUTDIR/objects.0001.exr OUTDIR/welded.0001.exr
        dermis seams OUTDIR/objects.json --res 320x320 --spp 128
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


def weld(head, part, path):
    """One OBJ of both meshes; `part`'s vertices at a head vertex's (printed) position become
    that vertex. make_head.py writes v and vn in pairs, so a vertex's normal shares its index."""
    hv, hvt, hvn, hf = head
    lv, lvt, lvn, lf = part
    at = {p: i for i, p in enumerate(hv)}
    remap, extra = {}, []
    for i, p in enumerate(lv):
        if p in at:
            remap[i] = at[p]
        else:
            remap[i] = len(hv) + len(extra)
            extra.append(i)
    with open(path, "w") as out:
        out.write("# meshes of examples/06_painted_head welded into one mesh\n")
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
    args = [a for a in sys.argv[1:] if a != "--constant"]
    if len(args) != 1:
        sys.exit(__doc__)
    constant = "--constant" in sys.argv[1:]
    out = os.path.abspath(args[0])
    os.makedirs(out, exist_ok=True)
    shot = json.load(open(os.path.join(HERE, "shot.json")))
    shot.pop("$schema", None)
    for o in shot["objects"]:
        o["mesh"] = os.path.normpath(os.path.join(HERE, o["mesh"]))
    skin = shot["materials"]["skin"]
    # why: a texture path is relative to the shot; these shots live elsewhere.
    for key in ("albedo", "bump"):
        skin[key]["texture"] = os.path.join(HERE, skin[key]["texture"])
    skin["coat"]["roughness"]["texture"] = os.path.join(HERE, skin["coat"]["roughness"]["texture"])
    if constant:
        skin["albedo"] = [0.56, 0.33, 0.25]
        skin["coat"]["roughness"] = 0.38
        skin["bump_scale"] = 0
    for name in ("ears", "lips"):
        shot["materials"][name] = json.loads(json.dumps(skin))
    shot["render"]["output"] = os.path.join(out, "objects.####.exr")
    json.dump(shot, open(os.path.join(out, "objects.json"), "w"), indent=1)

    mesh, n = read_obj(os.path.join(HERE, "meshes/head.obj")), 0
    for part in ("ear_l", "ear_r", "lips"):
        path = os.path.join(out, "welded_%s.obj" % part)
        n += weld(mesh, read_obj(os.path.join(HERE, "meshes/%s.obj" % part)), path)
        mesh = read_obj(path)
    shot["objects"] = [o for o in shot["objects"] if o["name"] not in ("ear_l", "ear_r", "lips")]
    shot["objects"][0]["mesh"] = path
    shot["render"]["output"] = os.path.join(out, "welded.####.exr")
    json.dump(shot, open(os.path.join(out, "welded.json"), "w"), indent=1)
    print("wrote %s/objects.json and welded.json (%d vertices of the ears and lips welded to the head)" % (out, n))


if __name__ == "__main__":
    main()
