#!/usr/bin/env python3
"""Writes data/sample.csv and data/sample.truth.json: a realistic scan of a
reference sphere, for the quick start and the CLI tests.

Scan plan (physics.md P1: what makes the frame observable): great circles about
the sphere's X, Y and Z axes and two latitude circles (+30, +60 degrees), each
at two deflection depths (0.05 and 0.30 mm), with a 20% tangential deflection
from friction against the scan direction. Points below -30 degrees elevation
are blocked by the sphere's stem and left out (method.md M5: "more than half a
circle"). Each circle at each depth is its own group.

Readings: x = s + A p (method.md M1), the tip centre on the sphere of radius
R + r; the deflection in machine frame is A p = d (n - 0.2 t) with n the outward
normal and t the scan direction. Measurement noise: 0.1 um (1 sigma) on every
scale and probe reading. Seeded: the same seed gives the same file.

This is a stand-in until the simulator (src/simulation) can write sample data;
the numbers are plain Python so that the file can be regenerated anywhere.
"""
import json
import math
import random
import sys

SEED = 20261213
R = 25.0          # certified sphere radius, mm
r = 2.5           # true tip radius, mm
CENTRE = (312.5, -148.25, -402.75)
DEPTHS = (0.05, 0.30)
FRICTION = 0.2
NOISE = 0.1e-3    # mm, 1 sigma
POINTS_PER_CIRCLE = 72
MIN_ELEVATION = math.radians(-30)


def unit(v):
    n = math.sqrt(sum(c * c for c in v))
    return tuple(c / n for c in v)


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0])


def matvec(m, v):
    return tuple(sum(m[i][j] * v[j] for j in range(3)) for i in range(3))


def inverse(m):
    a, b, c = m
    det = a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) \
        + a[2] * (b[0] * c[1] - b[1] * c[0])
    cof = [[(m[(j + 1) % 3][(i + 1) % 3] * m[(j + 2) % 3][(i + 2) % 3] -
             m[(j + 1) % 3][(i + 2) % 3] * m[(j + 2) % 3][(i + 1) % 3]) / det
            for j in range(3)] for i in range(3)]
    return cof


def true_matrix():
    # The paper's axes (method.md M8) with gains and a little cross-talk.
    x = unit((0.998062, 0.019898, 0.058962))
    y = (-0.017928, 0.999269, -0.033759)
    d = sum(a * b for a, b in zip(x, y))
    y = unit(tuple(b - d * a for a, b in zip(x, y)))
    z = cross(x, y)
    gains = (1.012, 0.991, 1.004)
    cols = [tuple(g * c for c in axis) for g, axis in zip(gains, (x, y, z))]
    cols[2] = tuple(c + 0.004 * e for c, e in zip(cols[2], x))  # cross-talk
    return [[cols[j][i] for j in range(3)] for i in range(3)]


def circles():
    """(name, normal(theta), tangent(theta)) for each circle."""
    out = []
    for axis in range(3):
        def normal(t, axis=axis):
            u, v = math.cos(t), math.sin(t)
            return [(0.0, u, v), (v, 0.0, u), (u, v, 0.0)][axis]

        def tangent(t, axis=axis):
            u, v = -math.sin(t), math.cos(t)
            return [(0.0, u, v), (v, 0.0, u), (u, v, 0.0)][axis]
        out.append(("great circle about " + "XYZ"[axis], normal, tangent))
    for elev in (30.0, 60.0):
        e = math.radians(elev)

        def normal(t, e=e):
            return (math.cos(e) * math.cos(t), math.cos(e) * math.sin(t),
                    math.sin(e))

        def tangent(t):
            return (-math.sin(t), math.cos(t), 0.0)
        out.append(("latitude %+g deg" % elev, normal, tangent))
    return out


def main(csv_path, truth_path):
    rng = random.Random(SEED)
    a = true_matrix()
    a_inv = inverse(a)
    rows = []
    groups = []
    group = 0
    for name, normal, tangent in circles():
        for depth in DEPTHS:
            for i in range(POINTS_PER_CIRCLE):
                t = 2 * math.pi * i / POINTS_PER_CIRCLE
                n = normal(t)
                if math.asin(max(-1.0, min(1.0, n[2]))) < MIN_ELEVATION:
                    continue
                tau = tangent(t)
                tip = tuple(c + (R + r) * ni for c, ni in zip(CENTRE, n))
                defl_m = tuple(depth * (ni - FRICTION * ti)
                               for ni, ti in zip(n, tau))
                s = tuple(x - d for x, d in zip(tip, defl_m))
                p = matvec(a_inv, defl_m)
                s = tuple(v + rng.gauss(0, NOISE) for v in s)
                p = tuple(v + rng.gauss(0, NOISE) for v in p)
                rows.append((s, p, group))
            groups.append({"group": group, "path": name, "depth_mm": depth})
            group += 1
    with open(csv_path, "w") as f:
        f.write("# probecal sample scan: written by scripts/make_sample_data.py"
                " (seed %d)\n" % SEED)
        f.write("# truth in sample.truth.json; units mm\n")
        f.write("sx,sy,sz,px,py,pz,group,orientation\n")
        for s, p, g in rows:
            f.write("%.6f,%.6f,%.6f,%.7f,%.7f,%.7f,%d,0\n" % (s + p + (g,)))
    truth = {
        "sphere_radius": R, "tip_radius": r, "sphere_center": list(CENTRE),
        "matrix": a, "friction_ratio": FRICTION, "noise_sigma_mm": NOISE,
        "seed": SEED, "groups": groups, "points": len(rows),
    }
    with open(truth_path, "w") as f:
        json.dump(truth, f, indent=2)
        f.write("\n")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "data/sample.csv",
         sys.argv[2] if len(sys.argv) > 2 else "data/sample.truth.json")
