#!/usr/bin/env python3
"""Writes the painted head of examples/06_painted_head: four meshes cut from one
surface (head, ear_l, ear_r, lips) and its UDIM albedo, bump and coat roughness paint.

The head is a (longitude, latitude) grid over a shaped ellipsoid; the ears and the lips are
rectangles of that grid, cut out of the head as separate meshes. Every mesh takes its
positions and its smooth normals from the same whole-grid computation, so the cuts are
seams of the meshes only, not of the surface: where the meshes meet they share vertices
and normals exactly. The ears bulge out of the grid with a displacement that vanishes,
with its slope, at their rectangle's edge.

The paint is a function of the grid parameters (and of the 3D direction, for noise), so it
is continuous across the cuts however the UVs are laid out: head in tile 1001 (longitude x
latitude), left ear 1002, right ear 1003, lips 1004. The pixels are written as binary
PPM/PGM here and turned into PNG by OpenImageIO's oiiotool.

Usage: make_head.py [OUTDIR]   (default: the directory of this script)
"""
import math
import os
import shutil
import subprocess
import sys
import tempfile

NLON, NLAT = 96, 48  # grid quads around and from pole to pole
PI = math.pi


def lon_of(i):  # i in [0, NLON]; the face looks down +z at lon 0 (i = NLON / 2)
    return -PI + 2 * PI * i / NLON


def lat_of(j):  # j in [0, NLAT], from the south pole
    return -PI / 2 + PI * j / NLAT


def gauss(x, s):
    return math.exp(-0.5 * (x / s) ** 2)


def bump01(x):
    """Smooth bump on [0, 1]: 0 with zero slope at both ends, 1 in the middle."""
    if x <= 0 or x >= 1:
        return 0.0
    return math.sin(PI * x) ** 2


# Rectangles of grid quads: (i0, i1, j0, j1), half-open in quads.
def grid_rect(lon0, lon1, lat0, lat1):
    return (round((lon0 + PI) / (2 * PI) * NLON), round((lon1 + PI) / (2 * PI) * NLON),
            round((lat0 + PI / 2) / PI * NLAT), round((lat1 + PI / 2) / PI * NLAT))


# why: each cut runs through plain skin a few texels away from the features it frames (the
# flap of an ear, the lips' bulge and paint), as an artist places cuts; a seam check then
# sees the seam, not the edge of a feature.
EAR_L = grid_rect(PI / 2 - 0.3, PI / 2 + 0.3, -0.33, 0.4)  # the head's left: +x
EAR_R = grid_rect(-PI / 2 - 0.3, -PI / 2 + 0.3, -0.33, 0.4)
LIPS = grid_rect(-0.5, 0.5, -0.74, -0.3)


def in_rect(r, i, j):
    return r[0] <= i < r[1] and r[2] <= j < r[3]


def rect_local(r, i, j):
    """(s, t) in [0, 1]^2 of grid vertex (i, j) within rectangle r."""
    return (i - r[0]) / (r[1] - r[0]), (j - r[2]) / (r[3] - r[2])


def direction(lon, lat):
    return (math.cos(lat) * math.sin(lon), math.sin(lat), math.cos(lat) * math.cos(lon))


def radial_shape(lon, lat):
    """Features of the face as a radial displacement (scene units)."""
    d = 0.0
    d += 0.15 * gauss(lon, 0.085) * gauss(lat + 0.03, 0.13)        # nose bridge and body
    d += 0.06 * gauss(lon, 0.07) * gauss(lat + 0.16, 0.05)         # nose tip
    d += 0.035 * gauss(lat - 0.24, 0.06) * gauss(lon, 0.45)        # brow ridge
    for side in (-1, 1):
        d -= 0.07 * gauss(lon - side * 0.33, 0.11) * gauss(lat - 0.11, 0.075)  # eye sockets
        d += 0.035 * gauss(lon - side * 0.55, 0.2) * gauss(lat + 0.08, 0.12)   # cheekbones
    d += 0.05 * gauss(lon, 0.2) * gauss(lat + 0.9, 0.11)            # chin
    d += 0.045 * gauss(lon, 0.2) * gauss(lat + 0.455, 0.035)        # upper lip
    d += 0.05 * gauss(lon, 0.18) * gauss(lat + 0.55, 0.04)          # lower lip
    d -= 0.02 * gauss(lon, 0.2) * gauss(lat + 0.502, 0.012)         # the mouth line
    return d


def position(i, j):
    lon, lat = lon_of(i), lat_of(j)
    x, y, z = direction(lon, lat)
    # An ellipsoid narrowing toward the jaw.
    jaw = 1.0 - 0.16 * max(0.0, -y)
    p = [0.78 * x * jaw, 1.0 * y, 0.86 * z * (1.0 - 0.06 * max(0.0, -y))]
    r = radial_shape(lon, lat)
    p = [p[0] + r * x, p[1] + r * y, p[2] + r * z]
    # The ears: a flap lifted off the side of the head, leaning back.
    for rect, side in ((EAR_L, 1), (EAR_R, -1)):
        if rect[0] <= i <= rect[1] and rect[2] <= j <= rect[3]:
            s, t = rect_local(rect, i, j)
            s, t = (s - 0.2) / 0.6, (t - 0.15) / 0.7  # the flap rises inside the cut
            h = 0.32 * bump01(s) ** 0.8 * bump01(t) ** 0.6 * (0.75 + 0.25 * t)
            bowl = 0.07 * bump01((s - 0.2) / 0.6) * bump01((t - 0.2) / 0.6)
            p[0] += side * (h - bowl)
            p[2] -= 0.35 * h
            p[1] += 0.08 * h
    return p


# --- value noise on the unit sphere's directions (continuous everywhere) -----------------

def _hash(ix, iy, iz, seed):
    h = (ix * 73856093) ^ (iy * 19349663) ^ (iz * 83492791) ^ (seed * 2654435761)
    h &= 0xFFFFFFFF
    h ^= h >> 13
    h = (h * 0x5BD1E995) & 0xFFFFFFFF
    h ^= h >> 15
    return h / 0xFFFFFFFF


def value_noise(x, y, z, seed):
    ix, iy, iz = math.floor(x), math.floor(y), math.floor(z)
    fx, fy, fz = x - ix, y - iy, z - iz
    sx, sy, sz = (f * f * (3 - 2 * f) for f in (fx, fy, fz))
    acc = 0.0
    for dx in (0, 1):
        for dy in (0, 1):
            for dz in (0, 1):
                w = (sx if dx else 1 - sx) * (sy if dy else 1 - sy) * (sz if dz else 1 - sz)
                acc += w * _hash(ix + dx, iy + dy, iz + dz, seed)
    return acc


def fbm(d, freq, seed, octaves=3):
    total, amp, norm = 0.0, 1.0, 0.0
    for o in range(octaves):
        f = freq * 2 ** o
        total += amp * value_noise(d[0] * f, d[1] * f, d[2] * f, seed + o)
        norm += amp
        amp *= 0.5
    return total / norm


def smoothstep(a, b, x):
    t = min(1.0, max(0.0, (x - a) / (b - a)))
    return t * t * (3 - 2 * t)


def ear_weight(lon, lat):
    w = 0.0
    for side in (1, -1):
        w = max(w, gauss(lon - side * PI / 2, 0.22) * gauss(lat - 0.02, 0.22))
    return w


def paint(lon, lat):
    """Linear albedo (Rec.709) at a grid parameter."""
    d = direction(lon, lat)
    base = [0.56, 0.33, 0.25]
    n = fbm(d, 4.0, 11)
    shade = 0.88 + 0.24 * n
    col = [c * shade for c in base]
    # Freckles: small darker spots where high-frequency noise peaks.
    f = fbm(d, 20.0, 23, 2)
    k = smoothstep(0.68, 0.8, f) * 0.35
    col = [c * (1 - k) + s * k for c, s in zip(col, (0.3, 0.15, 0.09))]
    # Blush on the cheeks, pinker ears.
    blush = 0.0
    for side in (-1, 1):
        blush += gauss(lon - side * 0.5, 0.16) * gauss(lat + 0.17, 0.12)
    blush += 0.8 * ear_weight(lon, lat)
    col = [col[0] * (1 + 0.18 * blush), col[1] * (1 - 0.12 * blush), col[2] * (1 - 0.08 * blush)]
    # Lips: red within a soft-edged ellipse around the mouth.
    lip = lip_mask(lon, lat)
    col = [c * (1 - lip) + l * lip for c, l in zip(col, (0.42, 0.1, 0.1))]
    # Eyebrows and painted eyes.
    for side in (-1, 1):
        u = lon - side * 0.33
        brow = gauss(lat - 0.255 + 0.25 * u * u, 0.02) * smoothstep(0.2, 0.1, abs(u))
        col = [c * (1 - 0.8 * brow) + b * 0.8 * brow for c, b in zip(col, (0.09, 0.05, 0.03))]
        eye = (u / 0.1) ** 2 + ((lat - 0.11) / 0.045) ** 2
        white = 1 - smoothstep(0.8, 1.0, eye)
        col = [c * (1 - white) + w * white for c, w in zip(col, (0.7, 0.68, 0.64))]
        iris = 1 - smoothstep(0.018, 0.026, math.hypot(u, lat - 0.11))
        col = [c * (1 - iris) + w * iris for c, w in zip(col, (0.12, 0.07, 0.04))]
    return [min(1.0, max(0.0, c)) for c in col]


def height(lon, lat):
    """Bump height in [0, 1]: pores everywhere, wrinkles on the forehead, creases on the lips."""
    d = direction(lon, lat)
    h = 0.5 + 0.5 * (fbm(d, 24.0, 41, 2) - 0.5)
    forehead = smoothstep(0.3, 0.4, lat) * smoothstep(0.75, 0.6, lat) * gauss(lon, 0.5)
    h += 0.2 * forehead * math.sin(lat * 90)
    lip = lip_mask(lon, lat)
    h -= 0.25 * lip * abs(math.sin(lon * 55)) ** 4
    return min(1.0, max(0.0, h))


def lip_mask(lon, lat):
    """1 on the lips, 0 off them, with a soft edge (the paint's red and the glossier coat)."""
    e = (lon / 0.3) ** 2 + ((lat + 0.505) / 0.085) ** 2
    return 1 - smoothstep(0.75, 1.05, e)


def coat_roughness(lon, lat):
    """The coat's roughness: 0.38 on the skin, 0.28 on the glossier lips. Painted rather than
    given per mesh: the lips' mesh reaches well beyond the lips, and a roughness that
    changed at the cut would put a real edge (a highlight's) along it."""
    return 0.38 - 0.10 * lip_mask(lon, lat)


def encode_srgb(v):
    v = min(1.0, max(0.0, v))
    e = 12.92 * v if v <= 0.0031308 else 1.055 * v ** (1 / 2.4) - 0.055
    return int(round(e * 255))


# --- meshes --------------------------------------------------------------------------------

def build():
    """Positions and smooth normals of the whole grid (vertex key (i mod NLON, j); the poles
    are single vertices)."""
    key = lambda i, j: (0, 0) if j == 0 else (0, NLAT) if j == NLAT else (i % NLON, j)
    pos = {}
    for j in range(NLAT + 1):
        for i in range(NLON + 1):
            k = key(i, j)
            if k not in pos:
                pos[k] = position(i if 0 < j < NLAT else 0, j)
    # Triangles of the whole surface, for the normals (area-weighted face normals).
    nrm = {k: [0.0, 0.0, 0.0] for k in pos}
    for j in range(NLAT):
        for i in range(NLON):
            for tri in quad_triangles(i, j):
                ks = [key(a, b) for a, b in tri]
                if len(set(ks)) < 3:
                    continue
                p0, p1, p2 = (pos[k] for k in ks)
                e1 = [p1[c] - p0[c] for c in range(3)]
                e2 = [p2[c] - p0[c] for c in range(3)]
                n = [e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]]
                for k in ks:
                    for c in range(3):
                        nrm[k][c] += n[c]
    for k, n in nrm.items():
        l = math.sqrt(sum(c * c for c in n)) or 1.0
        nrm[k] = [c / l for c in n]
    return key, pos, nrm


def quad_triangles(i, j):
    """The grid quad (i, j) as triangles (corners as (i, j)), wound outward; pole quads
    are single triangles."""
    a, b, c, d = (i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)
    if j == 0:
        return [(a, c, d)]
    if j == NLAT - 1:
        return [(a, b, c)]
    return [(a, b, c), (a, c, d)]


def head_uv(i, j):
    return (i / NLON, j / NLAT)


def patch_uv(rect, tile_u, i, j, aspect=1.0):
    s, t = rect_local(rect, i, j)
    m = 0.06
    if aspect >= 1:  # wide patch: full width, centred height
        hgt = (1 - 2 * m) / aspect
        return (tile_u + m + (1 - 2 * m) * s, 0.5 - hgt / 2 + hgt * t)
    wid = (1 - 2 * m) * aspect
    return (tile_u + 0.5 - wid / 2 + wid * s, m + (1 - 2 * m) * t)


def rect_aspect(rect):
    """Width over height of a rectangle on the surface (for undistorted texels)."""
    i0, i1, j0, j1 = rect
    lat = lat_of((j0 + j1) / 2)
    w = (lon_of(i1) - lon_of(i0)) * math.cos(lat)
    h = lat_of(j1) - lat_of(j0)
    return w / h


def write_obj(path, name, quads, key, pos, nrm, uv_of):
    vids, vts = {}, {}
    lines_v, lines_vt, lines_f = [], [], []
    for (i, j) in quads:
        corners = []
        ring = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)]
        if j == 0:
            ring = [(i, j), (i + 1, j + 1), (i, j + 1)]
        elif j == NLAT - 1:
            ring = [(i, j), (i + 1, j), (i + 1, j + 1)]
        for (a, b) in ring:
            k = key(a, b)
            if k not in vids:
                vids[k] = len(vids) + 1
                p, n = pos[k], nrm[k]
                lines_v.append("v %.5f %.5f %.5f" % tuple(p))
                lines_v.append("vn %.4f %.4f %.4f" % tuple(n))
            t = (a, b)
            if t not in vts:
                vts[t] = len(vts) + 1
                lines_vt.append("vt %.5f %.5f" % uv_of(a, b))
            corners.append("%d/%d/%d" % (vids[k], vts[t], vids[k]))
        lines_f.append("f " + " ".join(corners))
    # why: v and vn are written in pairs, so a vertex's normal has the vertex's index.
    with open(path, "w") as f:
        f.write("# %s of the painted head (examples/06_painted_head/make_head.py)\n" % name)
        f.write("\n".join(l for l in lines_v if l.startswith("v ")) + "\n")
        f.write("\n".join(l for l in lines_v if l.startswith("vn ")) + "\n")
        f.write("\n".join(lines_vt) + "\n")
        f.write("\n".join(lines_f) + "\n")


def write_image(path, w, h, fn, channels):
    """Binary PPM (3 channels) or PGM (1) of fn(x, y) -> list of byte values."""
    with open(path, "wb") as f:
        f.write(b"P6\n" if channels == 3 else b"P5\n")
        f.write(b"%d %d\n255\n" % (w, h))
        row = bytearray()
        for y in range(h):
            for x in range(w):
                row.extend(fn(x, y))
        f.write(bytes(row))


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__))
    os.makedirs(os.path.join(out, "meshes"), exist_ok=True)
    os.makedirs(os.path.join(out, "tex"), exist_ok=True)
    key, pos, nrm = build()
    rects = {"ear_l": EAR_L, "ear_r": EAR_R, "lips": LIPS}
    quads = {name: [] for name in ("head", "ear_l", "ear_r", "lips")}
    for j in range(NLAT):
        for i in range(NLON):
            owner = next((n for n, r in rects.items() if in_rect(r, i, j)), "head")
            quads[owner].append((i, j))
    tiles = {"ear_l": 1, "ear_r": 2, "lips": 3}
    for name, q in quads.items():
        if name == "head":
            uv = head_uv
        else:
            r, tu, asp = rects[name], tiles[name], rect_aspect(rects[name])
            uv = lambda a, b, r=r, tu=tu, asp=asp: patch_uv(r, tu, a, b, asp)
        write_obj(os.path.join(out, "meshes", name + ".obj"), name, q, key, pos, nrm, uv)

    # The paint, tile by tile: each texel's centre back to grid parameters.
    # why: about 125 texels per radian of surface on every tile (the head's tile spans 2 pi
    # by pi), so that the paint and the pores have the same detail on both sides of a cut.
    sizes = {1001: (768, 384), 1002: (104, 104), 1003: (104, 104), 1004: (128, 128)}
    layout = {1002: EAR_L, 1003: EAR_R, 1004: LIPS}
    tmp = tempfile.mkdtemp()
    try:
        for tile, (w, h) in sizes.items():
            def params(x, y, tile=tile, w=w, h=h):
                u, v = (x + 0.5) / w, 1 - (y + 0.5) / h  # row 0 is v = 1
                if tile == 1001:
                    return lon_of(u * NLON), lat_of(v * NLAT)
                r = layout[tile]
                asp = rect_aspect(r)
                m = 0.06
                if asp >= 1:
                    hgt = (1 - 2 * m) / asp
                    s, t = (u - m) / (1 - 2 * m), (v - (0.5 - hgt / 2)) / hgt
                else:
                    wid = (1 - 2 * m) * asp
                    s, t = (u - (0.5 - wid / 2)) / wid, (v - m) / (1 - 2 * m)
                # why: the margin repeats the island's edge (padding for the filter).
                s, t = min(1.0, max(0.0, s)), min(1.0, max(0.0, t))
                return lon_of(r[0] + s * (r[1] - r[0])), lat_of(r[2] + t * (r[3] - r[2]))

            albedo = os.path.join(tmp, "albedo.%d.ppm" % tile)
            bump = os.path.join(tmp, "bump.%d.pgm" % tile)
            rough = os.path.join(tmp, "roughness.%d.pgm" % tile)
            write_image(albedo, w, h, lambda x, y: bytes(encode_srgb(c) for c in paint(*params(x, y))), 3)
            write_image(bump, w, h, lambda x, y: bytes([int(round(255 * height(*params(x, y))))]), 1)
            write_image(rough, w, h, lambda x, y: bytes([int(round(255 * coat_roughness(*params(x, y))))]), 1)
            for src, dst in ((albedo, "albedo.%d.png" % tile), (bump, "bump.%d.png" % tile),
                             (rough, "roughness.%d.png" % tile)):
                subprocess.run(["oiiotool", src, "-o", os.path.join(out, "tex", dst)], check=True)
    finally:
        shutil.rmtree(tmp)


if __name__ == "__main__":
    main()
