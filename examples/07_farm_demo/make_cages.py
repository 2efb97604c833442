#!/usr/bin/env python3
"""Writes the farm demo's cage sequence: a translucent blob bouncing with squash and
stretch, one Catmull-Clark cage per frame (frames 0-25: the shot's frames 1-24 and the
frame on each side that an open shutter reaches), every frame with the same faces and UVs."""
import math, os

here = os.path.join(os.path.dirname(os.path.abspath(__file__)), "meshes")
SEGMENTS = 12
RINGS = 9          # latitude rings between the poles (the poles are closed by n-gons)
RADIUS = 0.42
PERIOD = 12.0      # frames per bounce
HEIGHT = 0.9       # apex height of the blob's bottom


def pose(t):
    """Bottom height, vertical scale and horizontal scale of the blob at frame t."""
    phase = (t / PERIOD) % 1.0
    lift = HEIGHT * 4 * phase * (1 - phase)
    speed = abs(HEIGHT * 4 * (1 - 2 * phase)) / (HEIGHT * 4)  # 0 at the apex, 1 at contact
    squash = 0.32 * max(0.0, 1 - lift / 0.12)                 # flattened while it touches
    stretch = 0.18 * speed * (1 - squash / 0.32)              # elongated while it falls fast
    sy = (1 - squash) * (1 + stretch)
    sxz = 1 / math.sqrt(sy)                                   # volume kept
    return lift, sy, sxz


def write_frame(path, t):
    lift, sy, sxz = pose(t)
    with open(path, "w") as f:
        f.write("# bouncing blob, frame %g: %d rings x %d segments (Catmull-Clark)\n" % (t, RINGS, SEGMENTS))
        for j in range(RINGS):
            theta = math.pi * (j + 0.5) / RINGS  # from the bottom pole up
            r = RADIUS * math.sin(theta) * sxz
            y = lift + RADIUS * sy * (1 - math.cos(theta))
            for i in range(SEGMENTS):
                a = 2 * math.pi * i / SEGMENTS
                f.write("v %.6f %.6f %.6f\n" % (r * math.cos(a), y, -r * math.sin(a)))
        for j in range(RINGS):
            for i in range(SEGMENTS + 1):
                f.write("vt %.5f %.5f\n" % (i / SEGMENTS, j / (RINGS - 1)))
        uvrow = SEGMENTS + 1
        for j in range(RINGS - 1):
            for i in range(SEGMENTS):
                a = j * SEGMENTS + i + 1
                b = j * SEGMENTS + (i + 1) % SEGMENTS + 1
                ta = j * uvrow + i + 1
                f.write("f %d/%d %d/%d %d/%d %d/%d\n" % (a, ta, b, ta + 1, b + SEGMENTS, ta + 1 + uvrow,
                                                         a + SEGMENTS, ta + uvrow))
        bottom = " ".join("%d/%d" % (i + 1, i + 1) for i in reversed(range(SEGMENTS)))
        top = " ".join("%d/%d" % ((RINGS - 1) * SEGMENTS + i + 1, (RINGS - 1) * uvrow + i + 1)
                       for i in range(SEGMENTS))
        f.write("f %s\nf %s\n" % (bottom, top))


os.makedirs(here, exist_ok=True)
for frame in range(0, 26):
    write_frame(os.path.join(here, "blob.%04d.obj" % frame), float(frame))
