"""One scene description for the Dermis / Cycles comparison, and the writers of both
renderers' inputs from it.

Everything either renderer needs is derived from SCENE below (and the variant), so the two
can only differ where the renderers themselves differ. The unit conversions are the ones
that make the two renderers compute the same integral:

- Area light: Blender's square area light of power P (W) and area A has radiance
  P / (4 A) (Cycles' eval_fac of 1/4 per unit area, not the physical 1/pi); Dermis's
  quad light takes radiance directly (docs/scene-format.md, `quad`).
- Subsurface: Cycles 3.4's Subsurface Scattering node, Christensen-Burley falloff, turns
  radius * scale into the Burley shape d = radius * scale / (4 pi) per channel and applies
  no albedo fit (bssrdf_setup_radius). Dermis's `burley` profile takes a mean free path l
  and uses d = l / s(A) with the searchlight fit s(A) = 1.85 - A + 7 |A - 0.8|^3
  (shading/bssrdf/profile.h, BurleyFit::searchlight_mfp), so Dermis gets l = d * s(A).
- No Fresnel at entry or exit in the node (Lambert exit): Dermis `boundary: lambert`.
- Cycles replaces a BSSRDF by a diffuse BSDF on any path with a diffuse ancestor, the
  subsurface exit bounce included: Dermis `diffuse_depth: 1`.
- Bounces: Cycles' max_bounces B allows B bounces after the first hit (B = 0 is direct
  light only); a subsurface walk is not a bounce there. Dermis's max_depth counts
  scattering events, 1 being direct light only: max_depth = B + 1.

Python 3 standard library only (Blender's Python has no numpy, and the driver imports
this module too).
"""
import copy
import hashlib
import json
import math
import os

SCENE = {
    "resolution": [320, 240],
    "camera": {"eye": [2.3, 0.55, 4.7], "target": [0.0, -0.12, 0.0], "up": [0, 1, 0], "fov_y": 36.0},
    # One-sided 1 x 1 square light, emitting towards `target`.
    "light": {"center": [-2.1, 2.6, 2.3], "target": [0.0, 0.0, 0.0], "size": 1.0, "power": 100.0},
    "world": 0.1,  # constant grey radiance
    "floor": {"height": -1.42, "half_size": 12.0, "albedo": 0.5},
    "head": {
        "subdiv_level": 3,
        "cage_resolution": 9,  # quads per cube-face edge: 6 * 9 * 9 = 486 cage quads
        "albedo": 1.0,
        "radius": [1.0, 0.2, 0.1],
        "scale": 0.1,
    },
    "max_bounces": 7,
    # Transform blur: the head moves and turns per frame; frame 1 is rendered with the shutter
    # open over [1 - shutter / 2, 1 + shutter / 2] (Blender's centred shutter).
    "motion": {"translate_per_frame": [0.32, 0.0, 0.08], "rotate_deg_per_frame": 24.0, "axis": [0, 1, 0],
               "shutter": 0.5, "steps": 3},
    "filter": {"type": "box", "width": 1.0},
}

VARIANTS = ("static", "motion")


# --- small vector helpers ------------------------------------------------------------------
def sub(a, b):
    return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]


def add(a, b):
    return [a[0] + b[0], a[1] + b[1], a[2] + b[2]]


def mul(a, s):
    return [a[0] * s, a[1] * s, a[2] * s]


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def normalize(a):
    l = math.sqrt(dot(a, a))
    return [a[0] / l, a[1] / l, a[2] / l]


def look_at_frame(eye, target, up):
    """Camera-to-world axes (x right, y up, z backwards: the camera looks down -z)."""
    z = normalize(sub(eye, target))
    x = normalize(cross(up, z))
    y = cross(z, x)
    return x, y, z


def frame_matrix(x, y, z, t):
    """Row-major 4 x 4 with columns x, y, z and translation t (column vectors)."""
    return [[x[0], y[0], z[0], t[0]], [x[1], y[1], z[1], t[1]], [x[2], y[2], z[2], t[2]], [0.0, 0.0, 0.0, 1.0]]


# --- the head cage ---------------------------------------------------------------------------
def _bump(u, centre, width, amp, stretch=(1.0, 1.0, 1.0)):
    """Gaussian bump in direction space around the unit vector `centre`."""
    c = normalize(centre)
    d = [(u[i] - c[i]) / stretch[i] for i in range(3)]
    return amp * math.exp(-dot(d, d) / (2 * width * width))


def _head_point(u):
    """A stylised head: an ellipsoid (face towards +z, top +y) with a cranium, brow, eye
    sockets, nose, cheeks, chin, jaw, ears and a neck stub; `u` is a unit direction."""
    r = 1.0
    r += _bump(u, [0, 0.55, -0.6], 0.45, 0.10)  # cranium
    r += _bump(u, [0, 0.36, 0.93], 0.20, 0.08, (2.4, 0.7, 1.0))  # brow ridge
    for s in (-1, 1):
        r += _bump(u, [0.36 * s, 0.20, 0.91], 0.20, -0.14)  # eye socket
        r += _bump(u, [0.52 * s, -0.22, 0.82], 0.24, 0.06)  # cheek
        r += _bump(u, [1.0 * s, 0.0, -0.10], 0.20, 0.32, (0.5, 1.4, 0.8))  # ear
    r += _bump(u, [0, -0.04, 1.0], 0.20, 0.45, (0.8, 1.6, 1.0))  # nose
    r += _bump(u, [0, -0.70, 0.72], 0.22, 0.12)  # chin
    r += _bump(u, [0, -1.0, -0.1], 0.32, 0.42)  # neck stub
    p = [u[0] * r * 0.74, u[1] * r * 1.0, u[2] * r * 0.86]
    if p[1] < -0.25:  # narrower jaw and neck
        k = 1.0 - 0.22 * min(1.0, (-0.25 - p[1]) / 0.6)
        p[0] *= k
        p[2] *= 0.92 + 0.08 * k
    return p


def head_cage(n):
    """Closed quad cage: a cube of n x n quads per face projected to the sphere and shaped
    by _head_point. Faces wind counter-clockwise seen from outside."""
    index = {}
    verts, faces = [], []

    def vid(ijk):
        if ijk not in index:
            c = [2.0 * v / n - 1.0 for v in ijk]
            index[ijk] = len(verts)
            verts.append(_head_point(normalize(c)))
        return index[ijk]

    # Each face: a fixed axis at 0 or n, two running axes ordered so that (a x b) points out.
    for axis in range(3):
        for side in (0, n):
            a, b = (axis + 1) % 3, (axis + 2) % 3
            if side == 0:
                a, b = b, a
            for i in range(n):
                for j in range(n):
                    quad = []
                    for di, dj in ((0, 0), (1, 0), (1, 1), (0, 1)):
                        ijk = [0, 0, 0]
                        ijk[axis], ijk[a], ijk[b] = side, i + di, j + dj
                        quad.append(vid(tuple(ijk)))
                    faces.append(quad)
    # Outward orientation check by the signed volume.
    vol = 0.0
    for f in faces:
        for k in (1, 2):
            vol += dot(verts[f[0]], cross(verts[f[k]], verts[f[k + 1]]))
    if vol < 0:
        faces = [list(reversed(f)) for f in faces]
    return verts, faces


def write_obj(path, verts, faces, note):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write("# %s\n" % note)
        for v in verts:
            f.write("v %.6f %.6f %.6f\n" % tuple(v))
        for q in faces:
            f.write("f %s\n" % " ".join(str(i + 1) for i in q))
    os.replace(tmp, path)


def floor_mesh(desc):
    h, s = desc["floor"]["height"], desc["floor"]["half_size"]
    verts = [[-s, h, -s], [-s, h, s], [s, h, s], [s, h, -s]]  # counter-clockwise seen from +y
    return verts, [[0, 1, 2, 3]]


# --- derived quantities ----------------------------------------------------------------------
def light_geometry(desc):
    """Centre, unit emission direction and the two half-edge axes of the square light."""
    L = desc["light"]
    d = normalize(sub(L["target"], L["center"]))
    # Blender's area light emits along its local -Z: local Z = -d; X, Y span the square.
    z = mul(d, -1.0)
    up = [0, 1, 0] if abs(z[1]) < 0.99 else [1, 0, 0]
    x = normalize(cross(up, z))
    y = cross(z, x)
    return L["center"], d, x, y


def light_radiance(desc):
    a = desc["light"]["size"] ** 2
    return desc["light"]["power"] / (4.0 * a)


def burley_fit_searchlight(a):
    """Dermis's BurleyFit::searchlight_mfp (Christensen and Burley 2015, eq. 5)."""
    a = min(max(a, 0.0), 1.0)
    return 1.85 - a + 7.0 * abs(a - 0.8) ** 3


def dermis_mean_free_path(desc):
    h = desc["head"]
    s = burley_fit_searchlight(h["albedo"])
    return [r * h["scale"] / (4.0 * math.pi) * s for r in h["radius"]]


def head_transform_keys(desc, variant):
    """(frame, translate, rotate_deg) keys of the head: one static pose, or keys at frames 0 and
    2 around the rendered frame 1 (linear in both renderers)."""
    if variant == "static":
        return [(1, [0.0, 0.0, 0.0], 0.0)]
    m = desc["motion"]
    t = m["translate_per_frame"]
    return [(0, mul(t, -1.0), -m["rotate_deg_per_frame"]), (2, t, m["rotate_deg_per_frame"])]


# --- Dermis shot ------------------------------------------------------------------------------
def dermis_shot(desc, variant, cage_path, floor_path):
    cam = desc["camera"]
    x, y, z = look_at_frame(cam["eye"], cam["target"], cam["up"])
    c2w = frame_matrix(x, y, z, cam["eye"])
    centre, d, lx, ly = light_geometry(desc)
    size = desc["light"]["size"]
    # Dermis's quad emits towards cross(edge_u, edge_v) = d: edge_u along Blender's local Y,
    # edge_v along its local X (cross(Y, X) = -Z = d).
    eu, ev = mul(ly, size), mul(lx, size)
    corner = sub(sub(centre, mul(eu, 0.5)), mul(ev, 0.5))
    h = desc["head"]
    shot = {
        "version": 1,
        "render": {
            "resolution": desc["resolution"],
            "spp": 16,
            "max_depth": desc["max_bounces"] + 1,
            "seed": 0,
            "filter": dict(desc["filter"]),
            "output": "frame.####.exr",
            "aovs": ["albedo"],
            "frames": 1,
            "fps": 24,
        },
        "camera": {"fov": cam["fov_y"], "matrix": [v for row in c2w for v in row]},
        "lights": [
            {"type": "quad", "name": "key", "corner": corner, "edge_u": eu, "edge_v": ev,
             "intensity": light_radiance(desc)},
            {"type": "environment", "name": "world", "color": desc["world"], "intensity": 1.0},
        ],
        "materials": {
            "head": {"type": "subsurface", "albedo": h["albedo"], "radius": dermis_mean_free_path(desc), "scale": 1.0,
                     "profile": "burley", "boundary": "lambert", "diffuse_depth": 1},
            "floor": {"type": "diffuse", "albedo": desc["floor"]["albedo"]},
        },
        "objects": [],
    }
    head = {"name": "head", "mesh": cage_path, "material": "head",
            "subdiv": {"scheme": "catmull-clark", "level": h["subdiv_level"]}}
    keys = head_transform_keys(desc, variant)
    ax = desc["motion"]["axis"]
    if variant == "static":
        head["transform"] = {"translate": keys[0][1], "rotate": [keys[0][2]] + ax}
    else:
        head["animation"] = {"interpolation": "linear",
                             "keys": [{"frame": f, "translate": t, "rotate": [r] + ax} for f, t, r in keys]}
        head["motion_samples"] = desc["motion"]["steps"]
        half = desc["motion"]["shutter"] / 2
        shot["camera"]["shutter"] = [-half, half]
    shot["objects"] = [head, {"name": "floor", "mesh": floor_path, "material": "floor"}]
    return shot


# --- Blender job --------------------------------------------------------------------------------
def blender_job(desc, variant, cage_path, floor_path):
    """Everything blender_scene.py needs, in plain numbers (it does no unit conversion)."""
    cam = desc["camera"]
    x, y, z = look_at_frame(cam["eye"], cam["target"], cam["up"])
    centre, d, lx, ly = light_geometry(desc)
    ldir_z = mul(d, -1.0)
    h = desc["head"]
    return {
        "resolution": desc["resolution"],
        "camera_matrix": frame_matrix(x, y, z, cam["eye"]),
        "fov_y": cam["fov_y"],
        "light_matrix": frame_matrix(lx, ly, ldir_z, centre),
        "light_size": desc["light"]["size"],
        "light_power": desc["light"]["power"],
        "world": desc["world"],
        "floor_obj": floor_path,
        "floor_albedo": desc["floor"]["albedo"],
        "head_obj": cage_path,
        "head_level": h["subdiv_level"],
        "sss_color": h["albedo"],
        "sss_radius": h["radius"],
        "sss_scale": h["scale"],
        "max_bounces": desc["max_bounces"],
        "filter_width": desc["filter"]["width"],
        "head_keys": head_transform_keys(desc, variant),
        "axis": desc["motion"]["axis"],
        "motion_blur": variant == "motion",
        "shutter": desc["motion"]["shutter"],
        # Cycles' object motion_steps s gives 2^s + 1 time steps (object_motion_steps).
        "motion_steps": max(1, int(round(math.log2(desc["motion"]["steps"] - 1)))),
    }


def settings_hash(obj):
    return hashlib.sha256(json.dumps(obj, sort_keys=True).encode()).hexdigest()[:16]


def write_assets(desc, folder):
    """Writes the head cage and the floor into `folder`; returns their paths."""
    os.makedirs(folder, exist_ok=True)
    verts, faces = head_cage(desc["head"]["cage_resolution"])
    cage = os.path.join(folder, "head_cage.obj")
    write_obj(cage, verts, faces, "stylised head cage, %d quads (Catmull-Clark)" % len(faces))
    fv, ff = floor_mesh(desc)
    floor = os.path.join(folder, "floor.obj")
    write_obj(floor, fv, ff, "floor quad facing +y")
    return cage, floor


def scene_for(variant, desc=None):
    d = copy.deepcopy(desc or SCENE)
    d["variant"] = variant
    return d


def write_inputs(folder, variant, desc=None):
    """Writes the assets, the Dermis shot and the Blender job of one variant under `folder`;
    returns the shot's and the job's paths."""
    d = scene_for(variant, desc)
    cage, floor = write_assets(d, os.path.join(folder, "assets"))
    vdir = os.path.join(folder, variant)
    os.makedirs(vdir, exist_ok=True)
    shot, job = os.path.join(vdir, "dermis.json"), os.path.join(vdir, "cycles_job.json")
    for path, obj in ((shot, dermis_shot(d, variant, cage, floor)), (job, blender_job(d, variant, cage, floor))):
        with open(path + ".tmp", "w") as f:
            json.dump(obj, f, indent=1)
        os.replace(path + ".tmp", path)
    return shot, job


if __name__ == "__main__":
    import argparse

    ap = argparse.ArgumentParser(description="Write the comparison scene's inputs without rendering.")
    ap.add_argument("--write", required=True, metavar="DIR", help="folder for assets/, static/ and motion/")
    a = ap.parse_args()
    for v in VARIANTS:
        print("%s: %s, %s" % ((v,) + write_inputs(a.write, v)))
