#!/usr/bin/env python3
"""Generates the bundled sample objects: data/bottle.obj, data/apple.ply (meshes)
and data/mug.ply, data/phone.ply, data/toy_car.ply, data/horse.ply (point
clouds with normals), the paper's six Table 1 objects.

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

mug.ply     closed cylinder r = 40 mm, 95 mm tall, with a handle: a torus
            (major radius 28 mm, tube radius 6 mm) in the x-z plane at x = 40 mm.
phone.ply   a 70 x 145 x 8 mm slab.
toy_car.ply body 90 x 40 x 20 mm from z = 8 mm, cabin 45 x 36 x 15 mm on it,
            four wheels r = 9 mm, 8 mm wide, axles along y at x = +-28 mm.
horse.ply   an animal figure, 135 mm long and 124 mm tall: ellipsoid body,
            neck, head and tail, four cylindrical legs.
The four clouds are binary-free ASCII PLY "x y z nx ny nz": every primitive's
surface is sampled about CLOUD_SPACING apart with its analytic outward
normal, and points inside another primitive of the object are dropped, so
each file is the surface of the union, as a scanner with normals would give.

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


# Point-cloud objects (metres).
CLOUD_SPACING = 0.0025
INSIDE_EPS = 1e-6


class Ellipsoid:
    def __init__(self, c, r):
        self.c, self.r = c, r

    def inside(self, p):
        return sum(((p[k] - self.c[k]) / self.r[k]) ** 2 for k in range(3)) < 1.0 - INSIDE_EPS

    def sample(self):
        # Fibonacci points on the unit sphere, stretched; count by the
        # Knud Thomsen area estimate.
        a, b, c = self.r
        pw = 1.6075
        area = 4 * math.pi * (((a * b) ** pw + (a * c) ** pw + (b * c) ** pw) / 3) ** (1 / pw)
        n = max(12, round(area / CLOUD_SPACING ** 2))
        ga = math.pi * (3 - math.sqrt(5))
        out = []
        for i in range(n):
            z = 1 - 2 * (i + 0.5) / n
            s = math.sqrt(max(0.0, 1 - z * z))
            u = (s * math.cos(ga * i), s * math.sin(ga * i), z)
            p = tuple(self.c[k] + self.r[k] * u[k] for k in range(3))
            g = [u[k] / self.r[k] for k in range(3)]  # gradient direction
            gl = math.sqrt(sum(x * x for x in g))
            out.append((p, tuple(x / gl for x in g)))
        return out


class Box:
    def __init__(self, c, h):
        self.c, self.h = c, h

    def inside(self, p):
        return all(abs(p[k] - self.c[k]) < self.h[k] - INSIDE_EPS for k in range(3))

    def sample(self):
        out = []
        for k in range(3):  # the two faces normal to axis k
            i, j = [a for a in range(3) if a != k]
            ni = max(1, round(2 * self.h[i] / CLOUD_SPACING))
            nj = max(1, round(2 * self.h[j] / CLOUD_SPACING))
            for sgn in (-1.0, 1.0):
                for a in range(ni + 1):
                    for b in range(nj + 1):
                        p = [0.0, 0.0, 0.0]
                        p[k] = self.c[k] + sgn * self.h[k]
                        p[i] = self.c[i] - self.h[i] + 2 * self.h[i] * a / ni
                        p[j] = self.c[j] - self.h[j] + 2 * self.h[j] * b / nj
                        n = [0.0, 0.0, 0.0]
                        n[k] = sgn
                        out.append((tuple(p), tuple(n)))
        return out


class Cylinder:
    """Closed cylinder about the axis `axis` (0 x, 1 y, 2 z) through c."""

    def __init__(self, c, r, half, axis):
        self.c, self.r, self.half, self.axis = c, r, half, axis

    def _frame(self):
        a = self.axis
        return a, (a + 1) % 3, (a + 2) % 3

    def inside(self, p):
        a, i, j = self._frame()
        d = [p[k] - self.c[k] for k in range(3)]
        return (abs(d[a]) < self.half - INSIDE_EPS and
                d[i] ** 2 + d[j] ** 2 < (self.r - INSIDE_EPS) ** 2)

    def sample(self):
        a, i, j = self._frame()
        out = []
        m = max(8, round(2 * math.pi * self.r / CLOUD_SPACING))
        nz = max(1, round(2 * self.half / CLOUD_SPACING))
        for q in range(nz + 1):
            t = -self.half + 2 * self.half * q / nz
            for s in range(m):
                ph = 2 * math.pi * s / m
                p, n = [0.0] * 3, [0.0] * 3
                p[a] = self.c[a] + t
                p[i] = self.c[i] + self.r * math.cos(ph)
                p[j] = self.c[j] + self.r * math.sin(ph)
                n[i], n[j] = math.cos(ph), math.sin(ph)
                out.append((tuple(p), tuple(n)))
        rings = max(1, round(self.r / CLOUD_SPACING))
        for sgn in (-1.0, 1.0):  # caps: concentric rings
            for q in range(rings + 1):
                rr = self.r * q / rings
                mm = 1 if q == 0 else max(6, round(2 * math.pi * rr / CLOUD_SPACING))
                for s in range(mm):
                    ph = 2 * math.pi * s / mm
                    p, n = [0.0] * 3, [0.0] * 3
                    p[a] = self.c[a] + sgn * self.half
                    p[i] = self.c[i] + rr * math.cos(ph)
                    p[j] = self.c[j] + rr * math.sin(ph)
                    n[a] = sgn
                    out.append((tuple(p), tuple(n)))
        return out


class Torus:
    """Torus in the x-z plane (axis y) centred at c."""

    def __init__(self, c, big, small):
        self.c, self.big, self.small = c, big, small

    def inside(self, p):
        x, y, z = (p[k] - self.c[k] for k in range(3))
        return (math.hypot(x, z) - self.big) ** 2 + y * y < (self.small - INSIDE_EPS) ** 2

    def sample(self):
        out = []
        m = max(8, round(2 * math.pi * self.big / CLOUD_SPACING))
        k = max(8, round(2 * math.pi * self.small / CLOUD_SPACING))
        for a in range(m):
            u = 2 * math.pi * a / m
            for b in range(k):
                v = 2 * math.pi * b / k
                n = (math.cos(v) * math.cos(u), math.sin(v), math.cos(v) * math.sin(u))
                rr = self.big + self.small * math.cos(v)
                p = (self.c[0] + rr * math.cos(u), self.c[1] + self.small * math.sin(v),
                     self.c[2] + rr * math.sin(u))
                out.append((p, n))
        return out


def union_cloud(parts):
    """Surface samples of every part that lie inside no other part."""
    out = []
    for i, part in enumerate(parts):
        others = [q for j, q in enumerate(parts) if j != i]
        for p, n in part.sample():
            if not any(q.inside(p) for q in others):
                out.append((p, n))
    return out


def make_clouds():
    mm = 0.001
    mug = [Cylinder((0, 0, 47.5 * mm), 40 * mm, 47.5 * mm, 2),
           Torus((40 * mm, 0, 50 * mm), 28 * mm, 6 * mm)]
    phone = [Box((0, 0, 4 * mm), (35 * mm, 72.5 * mm, 4 * mm))]
    car = [Box((0, 0, 18 * mm), (45 * mm, 20 * mm, 10 * mm)),
           Box((-5 * mm, 0, 35.5 * mm), (22.5 * mm, 18 * mm, 7.5 * mm))]
    for x in (-28, 28):
        for y in (-20, 20):
            car.append(Cylinder((x * mm, y * mm, 9 * mm), 9 * mm, 4 * mm, 1))
    horse = [Ellipsoid((0, 0, 72 * mm), (45 * mm, 15 * mm, 18 * mm)),
             Ellipsoid((38 * mm, 0, 95 * mm), (10 * mm, 9 * mm, 22 * mm)),
             Ellipsoid((52 * mm, 0, 112 * mm), (18 * mm, 8 * mm, 9 * mm)),
             Ellipsoid((-52 * mm, 0, 70 * mm), (13 * mm, 3 * mm, 4 * mm))]
    for x in (-30, 30):
        for y in (-8, 8):
            horse.append(Cylinder((x * mm, y * mm, 30 * mm), 5 * mm, 30 * mm, 2))
    return {
        "mug.ply": ("closed cylinder r 40 mm, 95 mm tall, torus handle at x = 40 mm", mug),
        "phone.ply": ("slab 70 x 145 x 8 mm", phone),
        "toy_car.ply": ("body 90 x 40 x 20 mm, cabin, four wheels r 9 mm", car),
        "horse.ply": ("animal figure: ellipsoid body, neck, head, tail; four legs", horse),
    }


def write_cloud_ply(path, what, points):
    lines = [
        "ply",
        "format ascii 1.0",
        "comment %s - generated by %s (do not edit; rerun the script)"
        % (os.path.basename(path), GENERATOR),
        "comment units: metres; %s; point cloud with outward normals" % what,
        "element vertex %d" % len(points),
        "property float x",
        "property float y",
        "property float z",
        "property float nx",
        "property float ny",
        "property float nz",
        "end_header",
    ]
    lines += ["%s %s %s %s %s %s" % (fmt(p[0]), fmt(p[1]), fmt(p[2]),
                                     "%.5f" % n[0], "%.5f" % n[1], "%.5f" % n[2])
              for (p, n) in points]
    text = "\n".join(lines) + "\n"
    text = text.replace("-0.00000 ", "0.00000 ").replace("-0.00000\n", "0.00000\n")
    with open(path, "w", encoding="ascii", newline="\n") as f:
        f.write(text)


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
    for name, (what, parts) in make_clouds().items():
        pts = union_cloud(parts)
        write_cloud_ply(os.path.join(outdir, name), what, pts)
        print("%s: %d points with normals" % (name, len(pts)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
