#!/usr/bin/env python3
"""Writes the many-lights example's shot.json: 100 small lights (quads and spheres) in a
10 x 10 grid over a floor, powers spread log-uniformly over two decades, warm to cool.
Deterministic (fixed seed), so the file in the repository is what this script writes."""
import json, os, random

rng = random.Random(5)
lights = []
for i in range(100):
    x, z = 2.0 * (i % 10) - 9.0, 2.0 * (i // 10) - 9.0
    intensity = 4.0 * 100.0 ** rng.random()
    t = rng.random()
    color = [1.0, round(0.7 + 0.3 * t, 3), round(0.4 + 0.6 * t, 3)]
    y = round(2.0 + 1.5 * rng.random(), 3)
    if i % 3 == 0:
        lights.append({"name": "lantern%02d" % i, "type": "sphere", "color": color,
                       "intensity": round(intensity, 2), "center": [x, y, z], "radius": 0.1})
    else:
        # 0.3 x 0.3 panels facing down: cross(edge_u, edge_v) = -y.
        lights.append({"name": "panel%02d" % i, "type": "quad", "color": color,
                       "intensity": round(0.35 * intensity, 2), "corner": [x - 0.15, y, z - 0.15],
                       "edge_u": [0.3, 0, 0], "edge_v": [0, 0, 0.3]})
lights.append({"name": "night", "type": "environment", "color": [0.5, 0.6, 1.0], "intensity": 0.03})

shot = {
    "version": 1,
    "render": {"resolution": [640, 360], "spp": 16, "max_depth": 4, "seed": 1,
               "light_sampler": "bvh", "output": "../../out/many_lights/many_lights.####.exr"},
    "camera": {"fov": 45, "look_at": {"eye": [0.0, 9.0, 13.0], "target": [0.0, 0.0, 0.0]}},
    "lights": lights,
    "materials": {
        "floor": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]},
        "clay": {"type": "diffuse", "albedo": [0.8, 0.35, 0.2]},
        "glaze": {"type": "coated_diffuse", "albedo": [0.15, 0.3, 0.7], "roughness": 0.15, "ior": 1.5},
    },
    "objects": [
        {"name": "ball", "mesh": "../01_demo/meshes/sphere.obj", "material": "clay",
         "transform": {"translate": [-4.0, 1.0, -1.0]}},
        {"name": "ring", "mesh": "../01_demo/meshes/torus.obj", "material": "glaze",
         "transform": {"translate": [2.0, 0.7, 2.0], "rotate": [70, 1, 0, 0]}},
        {"name": "ball2", "mesh": "../01_demo/meshes/sphere.obj", "material": "glaze",
         "transform": {"translate": [3.5, 0.6, -4.5], "scale": 0.6}},
        {"name": "ground", "mesh": "../01_demo/meshes/floor.obj", "material": "floor"},
    ],
}

here = os.path.dirname(os.path.abspath(__file__))
with open(os.path.join(here, "shot.json"), "w") as f:
    f.write("{\n")
    keys = list(shot)
    for k, key in enumerate(keys):
        end = ",\n" if k + 1 < len(keys) else "\n"
        if key in ("lights", "objects"):
            f.write('  "%s": [\n' % key)
            items = shot[key]
            for j, item in enumerate(items):
                f.write("    " + json.dumps(item) + (",\n" if j + 1 < len(items) else "\n"))
            f.write("  ]" + end)
        else:
            f.write('  "%s": %s' % (key, json.dumps(shot[key])) + end)
    f.write("}\n")
