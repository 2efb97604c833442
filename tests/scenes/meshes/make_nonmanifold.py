#!/usr/bin/env python3
"""Writes the non-manifold cage corpus into nonmanifold/ next to this script (run it again
to regenerate): one cage per kind of topology that OpenSubdiv accepts and a manifold-only
reader would refuse, plus corpus.json, a shot that renders them all (three of them translucent, so that subsurface
probes cross fins, touching pieces and poles).

fin_cube.obj        cube [-1,1]^3 + a fin quad on its edge 5-6 (1-based): 3 faces on one edge
flipped_cube.obj    cube [-1,1]^3 whose top face (z = 1) is wound the other way
touching_cubes.obj  cubes [-1,1]^3 and [1,3]^3 sharing the one vertex (1,1,1)
quad_pole.obj       closed 8-sided cylinder whose caps are fans of quads [a b p p] that
                    repeat their pole vertex p (OpenSubdiv's quad-pole shape, closed)
edge100.obj         100 flat quad pages around one shared edge (the z axis, z in [0,1])
bowtie.obj          a 2x1 grid plus: a quad that visits a vertex twice [a b a c], a quad
                    collapsed to one vertex [p p p p] and one to two [a a a b]
loop_fin_tetra.obj  (Loop) regular tetrahedron + a fin triangle on one of its edges
"""
import math
import os

HERE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "nonmanifold")

CUBE_V = [(-1, -1, -1), (1, -1, -1), (1, 1, -1), (-1, 1, -1), (-1, -1, 1), (1, -1, 1), (1, 1, 1), (-1, 1, 1)]
# counter-clockwise seen from outside, 1-based
CUBE_F = [(5, 6, 7, 8), (2, 1, 4, 3), (6, 2, 3, 7), (1, 5, 8, 4), (8, 7, 3, 4), (1, 2, 6, 5)]


def write(name, comment, verts, faces, tags=()):
    with open(os.path.join(HERE, name), "w") as f:
        for line in comment.strip().splitlines():
            f.write("# " + line + "\n")
        for v in verts:
            f.write("v " + " ".join(f"{x:.6g}" for x in v) + "\n")
        for face in faces:
            f.write("f " + " ".join(str(i) for i in face) + "\n")
        for t in tags:
            f.write(t + "\n")


def fin_cube():
    verts = CUBE_V + [(-1, -2, 2), (1, -2, 2)]
    write("fin_cube.obj", "cube [-1,1]^3 with a fin on edge 5-6: three faces share that edge",
          verts, CUBE_F + [(5, 6, 10, 9)])


def flipped_cube():
    faces = list(CUBE_F)
    faces[0] = tuple(reversed(faces[0]))
    write("flipped_cube.obj", "cube [-1,1]^3 whose top face runs the other way round", CUBE_V, faces)


def touching_cubes():
    # Cube B = cube A + (2,2,2); its vertex 1 (-1,-1,-1)+2 = (1,1,1) is A's vertex 7.
    b_verts = [(x + 2, y + 2, z + 2) for (x, y, z) in CUBE_V]
    verts = CUBE_V + b_verts[1:]
    remap = {1: 7}
    for i in range(2, 9):
        remap[i] = 8 + i - 1
    faces = CUBE_F + [tuple(remap[i] for i in f) for f in CUBE_F]
    write("touching_cubes.obj", "two cubes sharing the vertex (1,1,1): a non-manifold vertex", verts, faces)


def quad_pole(n=8):
    rings = [(-1.0, 1.0), (0.0, 1.15), (1.0, 1.0)]
    verts = []
    for z, r in rings:
        for j in range(n):
            a = 2 * math.pi * j / n
            verts.append((r * math.cos(a), r * math.sin(a), z))
    top, bottom = len(verts) + 1, len(verts) + 2
    verts += [(0, 0, 1.3), (0, 0, -1.3)]

    def ring(k, j):
        return k * n + (j % n) + 1

    faces = []
    for k in range(len(rings) - 1):
        for j in range(n):
            faces.append((ring(k, j), ring(k, j + 1), ring(k + 1, j + 1), ring(k + 1, j)))
    for j in range(n):
        faces.append((ring(len(rings) - 1, j), ring(len(rings) - 1, j + 1), top, top))
        faces.append((ring(0, j + 1), ring(0, j), bottom, bottom))
    write("quad_pole.obj", "closed cylinder capped by quad poles: each cap quad repeats its pole vertex",
          verts, faces)


def edge100(n=100):
    verts = [(0, 0, 0), (0, 0, 1)]
    faces = []
    for i in range(n):
        a = 2 * math.pi * i / n
        c, s = math.cos(a), math.sin(a)
        verts += [(c, s, 0), (c, s, 1)]
        d, e = len(verts) - 1, len(verts)
        faces.append((1, d, e, 2))
    write("edge100.obj", "100 flat pages around the edge 1-2 (the z axis): one edge shared by 100 faces",
          verts, faces)


def bowtie():
    verts = [(0, 0, 0), (1, 0, 0), (2, 0, 0), (0, 1, 0), (1, 1, 0), (2, 1, 0),  # grid 1..6
             (3, 0, 0), (3, 1, 0), (4, 0.5, 0.3),  # bowtie 7 8 9 with 3 (a = 3)
             (1, 2, 0)]  # 10
    faces = [(1, 2, 5, 4), (2, 3, 6, 5),
             (3, 7, 3, 8),   # visits vertex 3 twice (not in a row)
             (9, 9, 9, 9),   # collapsed to one vertex
             (5, 5, 5, 10)]  # collapsed to two vertices
    write("bowtie.obj", "a grid, a quad that visits a vertex twice, and quads collapsed to one or two vertices",
          verts, faces)


def loop_fin_tetra():
    s = 1 / math.sqrt(3)
    verts = [(s, s, s), (s, -s, -s), (-s, s, -s), (-s, -s, s), (1.2, 1.2, -1.2)]
    faces = [(1, 2, 3), (1, 4, 2), (1, 3, 4), (2, 4, 3), (1, 2, 5)]
    write("loop_fin_tetra.obj", "Loop: regular tetrahedron with a fin triangle on its edge 1-2", verts, faces)


def shot():
    objects = [
        ("fin_cube", "catmull-clark", (-6, 0, 0)), ("flipped_cube", "catmull-clark", (-3, 0, 0)),
        ("touching_cubes", "catmull-clark", (0, -1, 0)), ("quad_pole", "catmull-clark", (4, 0, 0)),
        ("edge100", "catmull-clark", (-6, 0, -4)), ("bowtie", "catmull-clark", (-2, 0, -4)),
        ("loop_fin_tetra", "loop", (3, 0, -4)),
    ]
    lines = []
    translucent = ("fin_cube", "touching_cubes", "quad_pole")  # subsurface probes cross their fins and cones
    for name, scheme, (x, y, z) in objects:
        sub = f'{{"scheme": "{scheme}", "level": 3}}' if name != "quad_pole" else \
            '{"scheme": "catmull-clark", "max_edge_pixels": 4, "max_level": 4}'
        material = "wax" if name in translucent else "clay"
        lines.append(f'    {{"name": "{name}", "mesh": "{name}.obj", "material": "{material}",\n'
                     f'     "transform": {{"translate": [{x}, {y}, {z}]}}, "subdiv": {sub}}}')
    text = ('{\n  "version": 1,\n  "render": {"resolution": [64, 36], "spp": 1},\n'
            '  "camera": {"look_at": {"eye": [0, 9, 14], "target": [-1, 0, -1]}, "fov": 50},\n'
            '  "lights": [{"type": "distant", "direction": [-0.3, -1, -0.5], "intensity": 3}],\n'
            '  "materials": {"clay": {}, "wax": {"type": "subsurface", "albedo": [0.9, 0.7, 0.5], "scale": 0.3}},\n'
            '  "objects": [\n' + ",\n".join(lines) + "\n  ]\n}\n")
    with open(os.path.join(HERE, "corpus.json"), "w") as f:
        f.write(text)


if __name__ == "__main__":
    os.makedirs(HERE, exist_ok=True)
    fin_cube()
    flipped_cube()
    touching_cubes()
    quad_pole()
    edge100()
    bowtie()
    loop_fin_tetra()
    shot()
