#!/usr/bin/env python3
"""Generates the bundled sample objects data/bottle.obj and data/apple.ply.

Python 3 standard library only, deterministic: running it again rewrites the
same bytes. Units are metres. Usage:

    python3 scripts/make_samples.py [OUTDIR]      # OUTDIR defaults to data/

bottle.obj  a closed bottle standing on z = 0 with its axis along +z: a
            cylindrical body of radius 35 mm up to 160 mm, a shoulder tapering
            (cosine profile) to a neck of radius 13 mm at 185 mm, the neck up to
            a total height of 220 mm; flat bottom and top caps filled with
            concentric rings. Side rings every ~2.5 mm of profile length with 96
            segments; cap rings 2.5 mm apart with segments in proportion to
            their radius.
apple.ply   ASCII PLY of a slightly squashed sphere centred at the origin:
            80 mm across in x and y, 72 mm tall along z; 80 latitude rings with
            vertices ~1.6 mm apart along each ring, plus the two poles.

Vertices are spread about evenly over each surface, as a scanner's would be:
the planner's PCA weighs every vertex alike.
"""

import math
import os
import sys

GENERATOR = "scripts/make_samples.py"

# Bottle (metres).
BODY_RADIUS = 0.035
BODY_HEIGHT = 0.160
SHOULDER_TOP = 0.185
NECK_RADIUS = 0.013
TOTAL_HEIGHT = 0.220
RING_SPACING = 0.0025
SEGMENTS = 96

# Apple (metres).
APPLE_RADIUS_XY = 0.040
APPLE_RADIUS_Z = 0.036
APPLE_RINGS = 80       # latitude rings between the poles
APPLE_SPACING = 0.0016  # m between neighbouring vertices of a ring


def fmt(v):
    """Fixed-point metres with 7 decimals (0.1 um); never prints -0."""
    s = "%.7f" % v
    if s.startswith("-") and float(s) == 0.0:
        s = s[1:]
    return s


def bottle_profile():
    """(r, z) samples along the side of the bottle, bottom rim to top rim."""
    def radius(z):
        if z <= BODY_HEIGHT:
            return BODY_RADIUS
        if z >= SHOULDER_TOP:
            return NECK_RADIUS
        u = (z - BODY_HEIGHT) / (SHOULDER_TOP - BODY_HEIGHT)
        return NECK_RADIUS + (BODY_RADIUS - NECK_RADIUS) * 0.5 * (1.0 + math.cos(math.pi * u))

    # Arc length of the profile by fine integration, then equal spacing in it.
    fine = 22000
    zs = [TOTAL_HEIGHT * i / fine for i in range(fine + 1)]
    rs = [radius(z) for z in zs]
    s = [0.0]
    for i in range(1, fine + 1):
        s.append(s[-1] + math.hypot(zs[i] - zs[i - 1], rs[i] - rs[i - 1]))
    length = s[-1]
    n = max(1, round(length / RING_SPACING))
    out = []
    j = 0
    for k in range(n + 1):
        target = length * k / n
        while j < fine and s[j + 1] < target:
            j += 1
        if k == n:
            out.append((rs[-1], zs[-1]))
            continue
        seg = s[j + 1] - s[j]
        t = 0.0 if seg <= 0.0 else (target - s[j]) / seg
        t = min(1.0, max(0.0, t))
        out.append((rs[j] + t * (rs[j + 1] - rs[j]), zs[j] + t * (zs[j + 1] - zs[j])))
    return out


def ring(r, z, segments):
    return [(r * math.cos(2.0 * math.pi * j / segments),
             r * math.sin(2.0 * math.pi * j / segments), z) for j in range(segments)]


def stitch(tris, a, ma, b, mb, outward):
    """Triangulates the band between ring A (ma vertices from index a) and
    ring B (mb from b), both starting at angle 0, by merging their angles
    (a zipper). With outward=True the faces of a band whose B lies further
    along the surface (up the side wall, inward on a top cap) face outward
    for a counter-clockwise ring; outward=False flips them."""
    i = j = 0
    while i < ma or j < mb:
        take_a = j == mb or (i < ma and (i + 1) * mb <= (j + 1) * ma)  # exact angle compare
        if take_a:
            t = (a + i % ma, a + (i + 1) % ma, b + j % mb)
            i += 1
        else:
            t = (a + i % ma, b + (j + 1) % mb, b + j % mb)
            j += 1
        tris.append(t if outward else (t[0], t[2], t[1]))


def fan(tris, centre, a, m, outward):
    for j in range(m):
        t = (centre, a + j, a + (j + 1) % m)
        tris.append(t if outward else (t[0], t[2], t[1]))


def make_bottle():
    """Vertices and triangles (0-based, outward counter-clockwise). The side
    rings have SEGMENTS vertices; cap rings fewer, in proportion to their
    radius, so the vertices stay about evenly spread (the planner's PCA weighs
    every vertex alike)."""
    verts = []
    tris = []

    def add_ring(r, z, m):
        start = len(verts)
        verts.extend(ring(r, z, m))
        return start

    def cap(rim, r_rim, z, up):
        # Concentric rings from the rim inward, then a centre fan; normal +z
        # for the top cap (up), -z for the bottom.
        n = max(1, round(r_rim / RING_SPACING))
        prev, m_prev = rim, SEGMENTS
        for k in range(n - 1, 0, -1):
            m = max(6, round(SEGMENTS * k / n))
            cur = add_ring(r_rim * k / n, z, m)
            stitch(tris, prev, m_prev, cur, m, up)
            prev, m_prev = cur, m
        centre = len(verts)
        verts.append((0.0, 0.0, z))
        fan(tris, centre, prev, m_prev, up)

    profile = bottle_profile()
    rings = [add_ring(r, z, SEGMENTS) for (r, z) in profile]
    for i in range(len(rings) - 1):
        stitch(tris, rings[i], SEGMENTS, rings[i + 1], SEGMENTS, True)
    cap(rings[0], profile[0][0], profile[0][1], up=False)
    cap(rings[-1], profile[-1][0], profile[-1][1], up=True)
    return verts, tris


def make_apple():
    """Latitude rings at equal polar steps; each ring holds vertices in
    proportion to its circumference (about APPLE_SPACING apart), so the
    vertices are about evenly spread over the surface."""
    verts = [(0.0, 0.0, -APPLE_RADIUS_Z)]
    rings = []
    for i in range(1, APPLE_RINGS + 1):
        phi = math.pi * i / (APPLE_RINGS + 1)  # from the south pole
        rz = -APPLE_RADIUS_Z * math.cos(phi)
        rxy = APPLE_RADIUS_XY * math.sin(phi)
        m = max(6, round(2.0 * math.pi * rxy / APPLE_SPACING))
        rings.append((len(verts), m))
        verts.extend(ring(rxy, rz, m))
    verts.append((0.0, 0.0, APPLE_RADIUS_Z))
    tris = []
    south, north = 0, len(verts) - 1
    fan(tris, south, rings[0][0], rings[0][1], False)
    for (a, ma), (b, mb) in zip(rings, rings[1:]):
        stitch(tris, a, ma, b, mb, True)
    fan(tris, north, rings[-1][0], rings[-1][1], True)
    return verts, tris


def write_obj(path, verts, tris):
    lines = [
        "# bottle.obj - generated by %s (do not edit; rerun the script)" % GENERATOR,
        "# units: metres; axis +z, base at z = 0; body r = 35 mm to 160 mm,",
        "# shoulder to neck r = 13 mm at 185 mm, total height 220 mm, closed caps",
        "# %d vertices, %d triangles" % (len(verts), len(tris)),
        "o bottle",
    ]
    lines += ["v %s %s %s" % (fmt(x), fmt(y), fmt(z)) for (x, y, z) in verts]
    lines += ["f %d %d %d" % (a + 1, b + 1, c + 1) for (a, b, c) in tris]
    with open(path, "w", encoding="ascii", newline="\n") as f:
        f.write("\n".join(lines) + "\n")


def write_ply(path, verts, tris):
    lines = [
        "ply",
        "format ascii 1.0",
        "comment apple.ply - generated by %s (do not edit; rerun the script)" % GENERATOR,
        "comment units: metres; squashed sphere 80 mm across (x, y), 72 mm tall (z)",
        "element vertex %d" % len(verts),
        "property float x",
        "property float y",
        "property float z",
        "element face %d" % len(tris),
        "property list uchar int vertex_indices",
        "end_header",
    ]
    lines += ["%s %s %s" % (fmt(x), fmt(y), fmt(z)) for (x, y, z) in verts]
    lines += ["3 %d %d %d" % t for t in tris]
    with open(path, "w", encoding="ascii", newline="\n") as f:
        f.write("\n".join(lines) + "\n")


def main(argv):
    here = os.path.dirname(os.path.abspath(__file__))
    outdir = argv[1] if len(argv) > 1 else os.path.join(here, "..", "data")
    os.makedirs(outdir, exist_ok=True)
    bv, bt = make_bottle()
    av, at = make_apple()
    write_obj(os.path.join(outdir, "bottle.obj"), bv, bt)
    write_ply(os.path.join(outdir, "apple.ply"), av, at)
    print("bottle.obj: %d vertices, %d triangles" % (len(bv), len(bt)))
    print("apple.ply: %d vertices, %d triangles" % (len(av), len(at)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
