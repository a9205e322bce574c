#!/usr/bin/env python3
"""An independent generator of reference-sphere scans for the studies.

Written from the model's equations alone (docs/method.md M1-M5 and the
richer probe models), with the Python 3 standard library only, so that the
studies do not test the simulator against itself. For each case it writes
CASE.csv (the scan, columns sx,sy,sz,px,py,pz,group,orientation, the format
`probecal inspect` and `calibrate` read) and CASE.truth.json (the truth and
the noise).

The model, per point of orientation k (orientation 0 the reference):
  tip centre       x = c + (R + r_k) n        n: outward unit normal
  deflection       D = d (n - f t)            d: touch depth, t: scan direction,
                                              f: tangential (friction) ratio
  probe reading    p solves A_k p + Q_k m(p) = D,
                   m(p) = (px^2, py^2, pz^2, px py, px pz, py pz)
  scale reading    s = x - D - offset_k + e,  e ~ N(0, sigma^2) per axis
so that x = s + A_k p + Q_k m(p) + offset_k up to the noise e. The noise is on
the scale readings only: its component along the normal, the residual's, is
then N(0, sigma^2) at every point whatever A_k (the Cramer-Rao bound's sigma).

Path: per orientation, the great circles about X, Y, Z (counterclockwise:
t = a x n), then latitude circles about Z at the given elevations, each at
each depth; N points a circle, n_j at angle 2 pi j / N. Groups numbered
(orientation, circle, depth) in that order.

Cases:
  head       an articulating head at three angles: the frame of orientation
             k is Rz(b_k) A_0 with b = 0, 30, 90 deg; the offsets are the
             stylus vector turned by the head (one tip radius): `frame` mode.
  star       a five-tip star stylus: balls of 1, 1.5, 2, 2.5, 3 mm, each tip
             its own offset and matrix (bending gains and directions): `tip`.
  quadratic  a non-linear probe, Q m(p) of about 2.5 um at |p| = 0.5 mm,
             scanned at 0.1, 0.3 and 0.5 mm: the `quadratic` model.
  linear     a linear probe (the control): the `linear` model.

Usage: generate_studies.py OUTPUT_DIR [--seed N]
"""

import argparse
import json
import math
import os
import random
import sys


def mat_vec(a, v):
    return [sum(a[i][j] * v[j] for j in range(len(v))) for i in range(len(a))]


def mat_mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(len(b)))
             for j in range(len(b[0]))] for i in range(len(a))]


def add(u, v):
    return [x + y for x, y in zip(u, v)]


def sub(u, v):
    return [x - y for x, y in zip(u, v)]


def scaled(a, v):
    return [a * x for x in v]


def norm(v):
    return math.sqrt(sum(x * x for x in v))


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0]]


def solve3(a, b):
    """Solves a x = b (3x3) by Cramer's rule."""
    def det(m):
        return (m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
                - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
                + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]))
    d = det(a)
    x = []
    for c in range(3):
        m = [row[:] for row in a]
        for i in range(3):
            m[i][c] = b[i]
        x.append(det(m) / d)
    return x


def rot_x(deg):
    a = math.radians(deg)
    return [[1, 0, 0], [0, math.cos(a), -math.sin(a)],
            [0, math.sin(a), math.cos(a)]]


def rot_y(deg):
    a = math.radians(deg)
    return [[math.cos(a), 0, math.sin(a)], [0, 1, 0],
            [-math.sin(a), 0, math.cos(a)]]


def rot_z(deg):
    a = math.radians(deg)
    return [[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0],
            [0, 0, 1]]


def diag(g):
    return [[g[0], 0, 0], [0, g[1], 0], [0, 0, g[2]]]


def terms(p):
    """m(p), the second-order terms in the order of Q's columns."""
    return [p[0] * p[0], p[1] * p[1], p[2] * p[2], p[0] * p[1], p[0] * p[2],
            p[1] * p[2]]


def reading(a, q, d):
    """The probe reading p with A p + Q m(p) = D, by Newton's method."""
    p = solve3(a, d)
    for _ in range(50):
        r = sub(add(mat_vec(a, p), mat_vec(q, terms(p))), d)
        if norm(r) <= 1e-15 * norm(d):
            return p
        dm = [[2 * p[0], 0, 0], [0, 2 * p[1], 0], [0, 0, 2 * p[2]],
              [p[1], p[0], 0], [p[2], 0, p[0]], [0, p[2], p[1]]]
        jac = [[a[i][j] + sum(q[i][l] * dm[l][j] for l in range(6))
                for j in range(3)] for i in range(3)]
        p = sub(p, solve3(jac, r))
    raise RuntimeError("no probe reading: quadratic terms too large")


def circles(latitudes):
    """(normal, tangent) functions of the angle, one per circle."""
    out = []
    for axis in range(3):  # great circles about X, Y, Z: (u, v) = next two
        iu, iv = (axis + 1) % 3, (axis + 2) % 3

        def great(q, iu=iu, iv=iv):
            n = [0.0, 0.0, 0.0]
            t = [0.0, 0.0, 0.0]
            n[iu], n[iv] = math.cos(q), math.sin(q)
            t[iu], t[iv] = -math.sin(q), math.cos(q)
            return n, t
        out.append(great)
    for elevation in latitudes:
        e = math.radians(elevation)

        def latitude(q, e=e):
            n = [math.cos(e) * math.cos(q), math.cos(e) * math.sin(q),
                 math.sin(e)]
            t = cross([0.0, 0.0, 1.0], n)
            return n, scaled(1.0 / norm(t), t)
        out.append(latitude)
    return out


def simulate(case, rng):
    """The rows of the scan CSV for `case`."""
    plan = case["plan"]
    big_r = case["sphere_radius"]
    center = case["sphere_center"]
    sigma = case["scale_noise_mm"]
    f = plan["friction_ratio"]
    paths = circles(plan["latitude_elevations_deg"])
    n_points = plan["points_per_circle"]
    rows = []
    group = 0
    for k, frame in enumerate(case["orientations"]):
        a, q, r = frame["matrix"], frame["quadratic"], frame["tip_radius"]
        offset = frame["offset"]
        for path in paths:
            for depth in plan["depths_mm"]:
                for j in range(n_points):
                    n, t = path(2.0 * math.pi * j / n_points)
                    x = add(center, scaled(big_r + r, n))
                    d = scaled(depth, sub(n, scaled(f, t)))
                    p = reading(a, q, d)
                    e = [rng.gauss(0.0, sigma) for _ in range(3)]
                    s = add(sub(sub(x, d), offset), e)
                    rows.append(s + p + [group, k])
                group += 1
    return rows


def frame(matrix, tip_radius, offset, quadratic=None):
    return {"matrix": matrix, "tip_radius": tip_radius, "offset": offset,
            "quadratic": quadratic or [[0.0] * 6 for _ in range(3)]}


def home_matrix():
    """A probe frame of gains near 1, slightly turned from the machine's."""
    return mat_mul(mat_mul(rot_z(2.0), rot_y(-1.5)),
                   mat_mul(rot_x(1.0), diag([1.012, 0.987, 1.004])))


def observable_plan(points, depths):
    return {"points_per_circle": points, "great_circles": True,
            "latitude_elevations_deg": [30.0, 60.0], "depths_mm": depths,
            "friction_ratio": 0.2}


def cases():
    out = {}
    a0 = home_matrix()

    # Head angles b = 0, 30, 90 deg about the machine's Z: the frame and
    # the stylus vector L turn with the head.
    stylus = [35.0, 0.0, -150.0]
    head = []
    for b in (0.0, 30.0, 90.0):
        turn = rot_z(b)
        head.append(frame(mat_mul(turn, a0), 4.0,
                          sub(mat_vec(turn, stylus), stylus)))
    out["head"] = {"model": "linear", "orientation_model": "frame",
                   "orientations": head, "scale_noise_mm": 0.0005,
                   "plan": observable_plan(36, [0.05, 0.3])}

    # A star stylus: tip 0 down, tips 1-4 along +X, +Y, -X, -Y, each with
    # its own bending (gains) and a direction turned with the tip.
    positions = [[0.0, 0.0, -60.0], [25.0, 0.0, -40.0], [0.0, 25.0, -40.0],
                 [-25.0, 0.0, -40.0], [0.0, -25.0, -40.0]]
    gains = [[1.01, 0.99, 1.0], [0.97, 1.02, 1.03], [1.03, 0.96, 0.99],
             [0.98, 1.04, 1.01], [1.02, 0.97, 0.98]]
    radii = [1.0, 1.5, 2.0, 2.5, 3.0]
    star = []
    for k in range(5):
        matrix = mat_mul(mat_mul(rot_z(3.0 * k), rot_x(-2.0 + k)),
                         diag(gains[k]))
        star.append(frame(matrix, radii[k],
                          sub(positions[k], positions[0])))
    out["star"] = {"model": "linear", "orientation_model": "tip",
                   "orientations": star, "scale_noise_mm": 0.0005,
                   "plan": observable_plan(36, [0.05, 0.3])}

    # Q of 0.01 mm^-1 on the squares: 2.5 um at |p| = 0.5 mm; the cross
    # terms smaller.
    quadratic = [[0.010, -0.004, 0.003, 0.002, 0.0, 0.001],
                 [0.002, 0.010, -0.003, 0.0, 0.002, -0.001],
                 [-0.003, 0.002, 0.010, 0.001, -0.002, 0.0]]
    out["quadratic"] = {"model": "quadratic", "orientation_model": "offset",
                        "orientations": [frame(a0, 5.0, [0.0] * 3,
                                               quadratic)],
                        "scale_noise_mm": 0.0005,
                        "plan": observable_plan(64, [0.1, 0.3, 0.5])}

    out["linear"] = {"model": "linear", "orientation_model": "offset",
                     "orientations": [frame(a0, 5.0, [0.0] * 3)],
                     "scale_noise_mm": 0.0005,
                     "plan": observable_plan(36, [0.05, 0.3])}
    for case in out.values():
        case["sphere_radius"] = 25.0
        case["sphere_center"] = [101.5, -42.25, 230.0]
    return out


def write(directory, name, case, seed):
    rng = random.Random("%s:%d" % (name, seed))
    rows = simulate(case, rng)
    csv_path = os.path.join(directory, name + ".csv")
    with open(csv_path + ".tmp", "w") as out:
        out.write("sx,sy,sz,px,py,pz,group,orientation\n")
        for row in rows:
            out.write(",".join(repr(float(v)) for v in row[:6]) +
                      ",%d,%d\n" % (row[6], row[7]))
    os.replace(csv_path + ".tmp", csv_path)
    first = case["orientations"][0]
    truth = {
        "format": "probecal-truth", "format_version": 2,
        "generator": "tests/studies/generate_studies.py", "case": name,
        "seed": seed, "model": case["model"],
        "orientation_model": case["orientation_model"],
        "sphere_radius": case["sphere_radius"],
        "sphere_center": case["sphere_center"],
        "tip_radius": first["tip_radius"], "matrix": first["matrix"],
        "quadratic": first["quadratic"],
        "offsets": [o["offset"] for o in case["orientations"]],
        "orientations": [dict(o, index=k)
                         for k, o in enumerate(case["orientations"])],
        "plan": case["plan"],
        "errors": {"scale_noise_mm": case["scale_noise_mm"],
                   "probe_noise_mm": 0.0},
        "num_points": len(rows),
    }
    truth_path = os.path.join(directory, name + ".truth.json")
    with open(truth_path + ".tmp", "w") as out:
        json.dump(truth, out, indent=1)
        out.write("\n")
    os.replace(truth_path + ".tmp", truth_path)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("output_dir")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--cases", default="head,star,quadratic,linear",
                        help="comma-separated case names")
    args = parser.parse_args()
    os.makedirs(args.output_dir, exist_ok=True)
    all_cases = cases()
    for name in args.cases.split(","):
        if name not in all_cases:
            sys.exit("generate_studies.py: unknown case '%s' (known: %s)" %
                     (name, ", ".join(all_cases)))
        write(args.output_dir, name, all_cases[name], args.seed)


if __name__ == "__main__":
    main()
