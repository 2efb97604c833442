#!/usr/bin/env python3
"""Writes the moving-skin example's subdivision cages: a head (a cube lattice pushed onto an
ellipsoid, with a nose and a brow) and two thin ears, separate meshes of one subsurface set."""
import math, os

here = os.path.join(os.path.dirname(os.path.abspath(__file__)), "meshes")


def cube_lattice(n):
    """Surface of the cube [-1, 1]^3 cut into n x n quads per face: unique vertices and
    outward-facing quads (counter-clockwise seen from outside)."""
    index, verts, faces = {}, [], []

    def vid(p):
        key = tuple(round(c * n) for c in p)
        if key not in index:
            index[key] = len(verts)
            verts.append(p)
        return index[key]

    for axis in range(3):
        for sign in (-1, 1):
            u_axis, v_axis = (axis + 1) % 3, (axis + 2) % 3
            for i in range(n):
                for j in range(n):
                    quad = []
                    for (a, b) in ((i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)):
                        p = [0.0, 0.0, 0.0]
                        p[axis] = sign
                        p[u_axis] = -1 + 2 * a / n
                        p[v_axis] = -1 + 2 * b / n
                        quad.append(vid(tuple(p)))
                    faces.append(quad if sign > 0 else quad[::-1])
    return verts, faces


def write(path, note, verts, faces):
    with open(path, "w") as f:
        f.write("# %s (Catmull-Clark cage)\n" % note)
        for p in verts:
            f.write("v %.5f %.5f %.5f\n" % p)
        for q in faces:
            f.write("f %s\n" % " ".join(str(i + 1) for i in q))


def head():
    verts, faces = cube_lattice(4)
    out = []
    for (x, y, z) in verts:
        r = math.sqrt(x * x + y * y + z * z)
        x, y, z = x / r, y / r, z / r
        # An egg: wider at the cranium, narrower at the jaw.
        sx = 0.42 * (1.0 + 0.12 * y)
        px, py, pz = sx * x, 0.55 * y, 0.47 * z
        # Nose: the front vertices just below the middle pushed forward; brow a little.
        if z > 0.8 and abs(x) < 0.3 and -0.35 < y < 0.1:
            pz += 0.14
        if z > 0.6 and 0.2 < y < 0.45:
            pz += 0.04
        out.append((px, py + 0.55, pz))
    return out, faces


def ear(side):
    """A thin rounded slab beside the head (translucent when backlit)."""
    verts, faces = cube_lattice(2)
    out = []
    for (x, y, z) in verts:
        out.append((side * (0.37 + 0.035 * (x + 1)), 0.55 + 0.15 * y, -0.03 + 0.1 * z))
    # Mirroring flips the winding: keep the faces outward.
    return out, faces if side > 0 else [q[::-1] for q in faces]


os.makedirs(here, exist_ok=True)
write(os.path.join(here, "head.obj"), "head", *head())
write(os.path.join(here, "ear_l.obj"), "left ear", *ear(1))
write(os.path.join(here, "ear_r.obj"), "right ear", *ear(-1))
