#!/usr/bin/env python3
"""Writes the small synthetic datasets the example configs use (csv_log format).

  configs/data/odometry_gps_2d/     odometry.csv (10 Hz), gps.csv (1 Hz, sigma 0.5 m),
                                    ground_truth.tum
  examples/custom_plugin/data/      odometry.csv (10 Hz), compass.csv (2 Hz, sigma 0.05 rad),
                                    ground_truth.tum
  configs/data/g2o_backend_only/    synthetic_2d.g2o: a 2D pose graph (100 poses on a
                                    figure-of-eight, odometry + loop closures) for
                                    configs/g2o_backend_only.yaml

The base drives at 1 m/s with a slowly varying yaw rate from (2, -1, 0.5) for 60 s.
Odometry: each true 0.1 s increment with a 2 % scale error, a 0.005 rad/s yaw-rate
bias and white noise (0.01 m, 0.002 rad), integrated from the origin (it drifts).
The same model as tests/runner/odometry_gps_dataset.h; seeded, so reruns give the
same files. Pure Python (no numpy).

  python3 scripts/make_example_data.py
"""
import math
import os
import random

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def compose(a, b):
    ax, ay, at = a
    bx, by, bt = b
    c, s = math.cos(at), math.sin(at)
    return (ax + c * bx - s * by, ay + s * bx + c * by, wrap(at + bt))


def wrap(a):
    return math.atan2(math.sin(a), math.cos(a))


def exp2(vx, vy, w):
    """SE(2) exponential of the twist (vx, vy, w)."""
    if abs(w) < 1e-12:
        return (vx, vy, w)
    s, c = math.sin(w), math.cos(w)
    a, b = s / w, (1.0 - c) / w
    return (a * vx - b * vy, b * vx + a * vy, w)


def simulate(duration=60.0, hz=10, seed=7):
    rng = random.Random(seed)
    dt = 1.0 / hz
    gt = (2.0, -1.0, 0.5)
    od = (0.0, 0.0, 0.0)
    rows = []
    for k in range(int(round(duration * hz)) + 1):
        t = k * dt
        rows.append((t, gt, od))
        omega = 0.05 + 0.15 * math.sin(2.0 * math.pi * t / 40.0)
        step = exp2(1.0 * dt, 0.0, omega * dt)
        gt = compose(gt, step)
        measured = (step[0] * 1.02 + 0.01 * rng.gauss(0, 1), step[1] + 0.01 * rng.gauss(0, 1),
                    step[2] + 0.005 * dt + 0.002 * rng.gauss(0, 1))
        od = compose(od, measured)
    return rows, rng


def write_common(folder, rows):
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, "odometry.csv"), "w") as f:
        f.write("t,x,y,theta\n")
        for t, _, (x, y, th) in rows:
            f.write(f"{t:.1f},{x:.9f},{y:.9f},{th:.9f}\n")
    with open(os.path.join(folder, "ground_truth.tum"), "w") as f:
        f.write("# timestamp tx ty tz qx qy qz qw\n")
        for t, (x, y, th), _ in rows:
            f.write(f"{t:.1f} {x:.9f} {y:.9f} 0 0 0 {math.sin(th / 2):.12f} "
                    f"{math.cos(th / 2):.12f}\n")


def write_pose_graph(path, poses=100, seed=5):
    """A noisy 2D pose graph: a figure-of-eight walk, odometry edges (sigma 0.05 m,
    0.01 rad), a loop closure to every pose within 1.5 m and at least 10 steps back;
    vertices are the composed noisy odometry."""
    rng = random.Random(seed)
    truth = [(0.0, 0.0, 0.0)]
    for i in range(1, poses):
        turn = 2.0 * math.pi / 25.0 * (1.0 if (i // 50) % 2 == 0 else -1.0)
        truth.append(compose(truth[-1], (1.0, 0.0, turn)))
    edges = []

    def measure(a, b):
        ax, ay, at = truth[a]
        bx, by, bt = truth[b]
        c, s = math.cos(at), math.sin(at)
        dx, dy = bx - ax, by - ay
        z = (c * dx + s * dy, -s * dx + c * dy, wrap(bt - at))
        return (z[0] + 0.05 * rng.gauss(0, 1), z[1] + 0.05 * rng.gauss(0, 1),
                wrap(z[2] + 0.01 * rng.gauss(0, 1)))

    for i in range(1, poses):
        edges.append((i - 1, i, measure(i - 1, i)))
    for i in range(poses):
        for j in range(0, i - 10):
            if math.hypot(truth[i][0] - truth[j][0], truth[i][1] - truth[j][1]) < 1.5:
                edges.append((j, i, measure(j, i)))
    pose = (0.0, 0.0, 0.0)
    with open(path, "w") as f:
        for i in range(poses):
            if i > 0:
                pose = compose(pose, edges[i - 1][2])
            f.write(f"VERTEX_SE2 {i} {pose[0]:.9f} {pose[1]:.9f} {pose[2]:.9f}\n")
        for a, b, (x, y, th) in edges:
            f.write(f"EDGE_SE2 {a} {b} {x:.9f} {y:.9f} {th:.9f} 400 0 0 400 0 10000\n")


def write_every(path, header, rows, every, line):
    """A CSV of a sensor sampled at every `every`-th row of `rows`: `header`,
    then line(t, x, y, theta) of the true pose at each of those rows."""
    with open(path, "w") as f:
        f.write(header + "\n")
        for k, (t, (x, y, th), _) in enumerate(rows):
            if k % every == 0:
                f.write(line(t, x, y, th) + "\n")


def main():
    folder = os.path.join(ROOT, "configs", "data", "g2o_backend_only")
    os.makedirs(folder, exist_ok=True)
    write_pose_graph(os.path.join(folder, "synthetic_2d.g2o"))

    rows, rng = simulate(seed=7)
    folder = os.path.join(ROOT, "configs", "data", "odometry_gps_2d")
    write_common(folder, rows)
    write_every(os.path.join(folder, "gps.csv"), "t,x,y", rows, 10,
                lambda t, x, y, th: f"{t:.1f},{x + 0.5 * rng.gauss(0, 1):.4f},"
                                    f"{y + 0.5 * rng.gauss(0, 1):.4f}")

    rows, rng = simulate(seed=11)
    folder = os.path.join(ROOT, "examples", "custom_plugin", "data")
    write_common(folder, rows)
    write_every(os.path.join(folder, "compass.csv"), "t,heading", rows, 5,
                lambda t, x, y, th: f"{t:.1f},{wrap(th + 0.05 * rng.gauss(0, 1)):.6f}")


if __name__ == "__main__":
    main()
