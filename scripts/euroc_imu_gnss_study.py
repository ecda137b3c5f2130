#!/usr/bin/env python3
"""Issue 12's EuRoC IMU + 1 Hz GNSS study (docs/imu.md, "What else was tried").

Two commands, standard library only (no numpy):

  sweep  runs configs/euroc_imu_gnss.yaml with `imu_preintegration` parameters
         replaced or added, once per GNSS noise draw (`simulate --seed`), and
         prints one markdown row: the ATE per seed and the mean.
           scripts/euroc_imu_gnss_study.py sweep noise_inflation=7 accel_random_walk=0.001
         A comma list sweeps a key (noise_inflation=5,7,10); several lists
         make a grid. Runs are sequential, under `nice -n 10`.
  fit    fits an accelerometer error model to the ground truth's position
         second differences, p(t+T) - 2 p(t) + p(t-T) = the hat-weighted
         double integral of a_W = R (a~ - b_a) + g over [t-T, t+T], and prints
         the RMS residual in m/s^2. Unknowns: gravity and a constant bias
         correction (model none), plus a world-frame rotation offset (rot),
         plus a 3x3 scale/misalignment matrix E, a_true = (I + E)(a~ - b_a)
         (fullrot). R is the ground truth's orientation with the gyro
         integrated between its 40 Hz rows (--rotation gt), or the gyro alone
         integrated from the first row (--rotation gyro).
           scripts/euroc_imu_gnss_study.py fit --window 1 --rotation gyro --model rot

Paths: --data (default ../shared/data/imu/euroc_v102_imu_gt_40s beside the
repository) and --binary (default build/apps/omnimapper/omnimapper).
"""
import argparse
import itertools
import math
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CONFIG = os.path.join(REPO, "configs", "euroc_imu_gnss.yaml")


# ---------------------------------------------------------------- sweep ----

def variant(base_text, params, data):
    """The config text with each `key: value` of the imu_preintegration entry
    replaced, keys it lacks appended, and the ground-truth path absolute."""
    gt = os.path.join(data, "mav0", "gt0", "data.csv")
    lines, out, in_imu, added = base_text.split("\n"), [], False, False
    for line in lines:
        if re.match(r"^  - type: ", line):
            in_imu = "imu_preintegration" in line
        m = re.match(r"^(\s+)(\w+): ([^#\s]+)", line)
        if in_imu and m and m.group(2) == "ground_truth":
            line = f"{m.group(1)}ground_truth: {gt}"
        if in_imu and m and m.group(2) in params:
            line = f"{m.group(1)}{m.group(2)}: {params[m.group(2)]}"
        out.append(line)
        if in_imu and not added and re.match(r"^\s+params:\s*$", line):
            indent = " " * (len(line) - len(line.lstrip()) + 2)
            for k, v in params.items():
                if not re.search(rf"^\s+{k}:", base_text, re.M):
                    out.append(f"{indent}{k}: {v}")
            added = True
    return "\n".join(out)


def run_once(binary, config_text, data, gnss, work):
    cfg = os.path.join(work, "config.yaml")
    with open(cfg, "w") as f:
        f.write(config_text)
    r = subprocess.run(["nice", "-n", "10", binary, "run", cfg, "--dataset", data, "--dataset",
                        gnss, "--output", os.path.join(work, "out"), "-q"],
                       capture_output=True, text=True)
    m = re.search(r"ground truth:\s+ATE ([0-9.]+) m", r.stdout + r.stderr)
    if r.returncode != 0 or not m:
        sys.exit(f"run failed:\n{r.stdout}{r.stderr}")
    return float(m.group(1))


def sweep(args):
    grid = {}
    for item in args.params:
        if "=" not in item:
            sys.exit(f"sweep: expected KEY=V1[,V2...], got '{item}'")
        key, values = item.split("=", 1)
        grid[key] = values.split(",")
    seeds = range(1, args.seeds + 1)
    base = open(CONFIG).read()
    work = tempfile.mkdtemp(prefix="euroc_imu_gnss_study_")
    try:
        sweep_in(args, grid, seeds, base, work)
    finally:
        shutil.rmtree(work, ignore_errors=True)


def sweep_in(args, grid, seeds, base, work):
    gt = os.path.join(args.data, "mav0", "gt0", "data.csv")
    for s in seeds:  # the same fixes as the docs' reproduce lines
        subprocess.run([args.binary, "simulate", "--from-ground-truth", gt, "--sensors", "gnss",
                        "--seed", str(s), "--gnss-rate", "1", "--gnss-sigma", "0.5",
                        "--duration", "38.9", "-o", os.path.join(work, f"gnss_{s}")],
                       check=True, capture_output=True)
    print("| " + " | ".join(grid) + " | " + " | ".join(f"seed {s}" for s in seeds) + " | mean |")
    print("|" + "---|" * (len(grid) + len(seeds) + 1))
    for values in itertools.product(*grid.values()):
        params = dict(zip(grid, values))
        text = variant(base, params, args.data)
        ates = [run_once(args.binary, text, args.data, os.path.join(work, f"gnss_{s}"), work)
                for s in seeds]
        print("| " + " | ".join(values) + " | " + " | ".join(f"{a:.3f}" for a in ates) +
              f" | {statistics.mean(ates):.3f} |", flush=True)


# ------------------------------------------------------------------ fit ----

def read_csv(path):
    rows = []
    for line in open(path):
        if line.startswith("#") or not line.strip():
            continue
        v = line.strip().split(",")
        rows.append([int(v[0])] + [float(x) for x in v[1:]])
    return rows


def qmul(a, b):
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return (w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2)


def qexp(w):
    th = math.sqrt(sum(x * x for x in w))
    if th < 1e-12:
        return (1.0, w[0] / 2, w[1] / 2, w[2] / 2)
    s = math.sin(th / 2) / th
    return (math.cos(th / 2), w[0] * s, w[1] * s, w[2] * s)


def rotate(q, v):
    w, x, y, z = q
    R = [[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
         [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
         [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]]
    return [sum(R[i][j] * v[j] for j in range(3)) for i in range(3)]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def solve(A, y):
    """Least squares through the normal equations (Gauss-Jordan, pivoting)."""
    n = len(A[0])
    M = [[sum(a[i] * a[j] for a in A) for j in range(n)] + [sum(a[i] * v for a, v in zip(A, y))]
         for i in range(n)]
    for c in range(n):
        p = max(range(c, n), key=lambda r: abs(M[r][c]))
        M[c], M[p] = M[p], M[c]
        for r in range(n):
            if r != c:
                f = M[r][c] / M[c][c]
                M[r] = [a - f * b for a, b in zip(M[r], M[c])]
    return [M[i][n] / M[i][i] for i in range(n)]


def fit(args):
    imu = read_csv(os.path.join(args.data, "mav0", "imu0", "data.csv"))
    gt = read_csv(os.path.join(args.data, "mav0", "gt0", "data.csv"))
    dt = (imu[1][0] - imu[0][0]) / 1e9
    index = {r[0]: i for i, r in enumerate(imu)}
    gt = [g for g in gt if g[0] in index]  # the rows inside the IMU (shared 5 ms grid)
    per_row = int(round((gt[1][0] - gt[0][0]) / 1e9 / dt))
    R, bias = {}, {}
    if args.rotation == "gyro":
        rows = {g[0]: g for g in gt}
        q, g = tuple(gt[0][4:8]), gt[0]
        for k in range(index[gt[0][0]], len(imu)):
            g = rows.get(imu[k][0], g)
            R[k], bias[k] = q, g
            q = qmul(q, qexp([(imu[k][1 + j] - g[11 + j]) * dt for j in range(3)]))
    else:
        for g in gt:
            q = tuple(g[4:8])
            for k in range(index[g[0]], min(index[g[0]] + per_row, len(imu))):
                R[k], bias[k] = q, g
                q = qmul(q, qexp([(imu[k][1 + j] - g[11 + j]) * dt for j in range(3)]))
    pos = {g[0]: g[1:4] for g in gt}
    T, n = args.window, int(round(args.window / dt))
    A, y = [], []
    for g in gt:
        i = index[g[0]]
        if i < n or i + n >= len(imu) or imu[i - n][0] not in pos or imu[i + n][0] not in pos:
            continue
        if any(k not in R for k in range(i - n, i + n)):
            continue
        lhs = [pos[imu[i + n][0]][j] - 2 * pos[g[0]][j] + pos[imu[i - n][0]][j] for j in range(3)]
        pred, Jb, JE, Jr = [0.0] * 3, [[0.0] * 3 for _ in range(3)], [[0.0] * 9 for _ in range(3)], \
            [[0.0] * 3 for _ in range(3)]
        for k in range(i - n, i + n):
            w = (T - abs((k - i + 0.5) * dt)) * dt  # the hat kernel at the step's middle
            f = [imu[k][4 + j] - bias[k][14 + j] for j in range(3)]
            Rf = rotate(R[k], f)
            pred = [a + w * b for a, b in zip(pred, Rf)]
            for c in range(3):
                e = [1.0 if j == c else 0.0 for j in range(3)]
                col, rot = rotate(R[k], e), cross(e, Rf)
                for r in range(3):
                    Jb[r][c] -= w * col[r]
                    Jr[r][c] += w * rot[r]
                    for m in range(3):
                        JE[r][3 * c + m] += w * col[r] * f[m]
        for r in range(3):
            row = [T * T if c == r else 0.0 for c in range(3)] + Jb[r]
            if args.model in ("rot", "fullrot"):
                row += Jr[r]
            if args.model == "fullrot":
                row += JE[r]
            A.append(row)
            y.append(lhs[r] - pred[r])
    x = solve(A, y)
    res = [v - sum(a * b for a, b in zip(row, x)) for row, v in zip(A, y)]
    rms = math.sqrt(sum(v * v for v in res) / len(res)) / (T * T)
    print(f"window {T} s, rotation {args.rotation}, model {args.model}: {len(A) // 3} windows, "
          f"RMS residual {rms:.4f} m/s^2")
    print("  gravity " + " ".join(f"{v:.4f}" for v in x[:3]) + " m/s^2, bias correction " +
          " ".join(f"{v:.4f}" for v in x[3:6]) + " m/s^2")
    if args.model in ("rot", "fullrot"):
        print("  world rotation offset " + " ".join(f"{v:.4f}" for v in x[6:9]) + " rad")
    if args.model == "fullrot":
        print("  E (row-major) " + " ".join(f"{v:.4f}" for v in x[9:]))


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--data", default=os.path.join(os.path.dirname(REPO), "shared", "data", "imu",
                                                   "euroc_v102_imu_gt_40s"))
    p.add_argument("--binary", default=os.path.join(REPO, "build", "apps", "omnimapper",
                                                     "omnimapper"))
    sub = p.add_subparsers(dest="command", required=True)
    s = sub.add_parser("sweep", help="ATE over GNSS seeds for parameter variants")
    s.add_argument("params", nargs="*", help="KEY=V1[,V2...] of imu_preintegration")
    s.add_argument("--seeds", type=int, default=8, help="seeds 1..N (default 8)")
    f = sub.add_parser("fit", help="accelerometer error model against the ground truth")
    f.add_argument("--window", type=float, default=1.0, help="T in s (default 1)")
    f.add_argument("--rotation", choices=["gt", "gyro"], default="gt")
    f.add_argument("--model", choices=["none", "rot", "fullrot"], default="rot")
    args = p.parse_args()
    args.data = os.path.abspath(args.data)
    if not os.path.isdir(os.path.join(args.data, "mav0")):
        sys.exit(f"no EuRoC data at {args.data} (expected mav0/ there; --data)")
    sweep(args) if args.command == "sweep" else fit(args)


if __name__ == "__main__":
    main()
