#!/usr/bin/env python3
"""The reference trajectory of a raw Radish log from its corrected log, on the raw log's clock.

    python3 benchmarks/radish_reference.py RAW.clf[.bz2|.gz] CORRECTED.log[.gz] OUT.tum [--stamp ipc|logger]

The corrected logs of the Radish / Freiburg set (GMapping-corrected Intel and MIT CSAIL) keep a
subset of the raw FLASER scans with their range readings unchanged, but print the stamps with 6
significant digits (CSAIL: every stamp is 1.13486e+09 or 1.13487e+09), so they cannot be
associated with an estimate by time. Each corrected scan is found instead in the raw log by its
readings (rounded to 1 cm; a scan whose readings occur twice in the raw log is left out), and its
corrected laser pose (x y theta) is written at that raw scan's stamp (ipc by default, the carmen
reader's default), as TUM (t x y z qx qy qz qw). Prints how many scans were matched; fails when a
corrected scan is not in the raw log.
"""
import argparse
import bz2
import gzip
import math
import sys


def open_text(path):
    with open(path, "rb") as f:
        magic = f.read(3)
    if magic[:2] == b"\x1f\x8b":
        return gzip.open(path, "rt")
    if magic == b"BZh":
        return bz2.open(path, "rt")
    return open(path, "r")


def flasers(path):
    """(readings key, laser pose (x, y, theta), ipc stamp text, logger stamp text, line) per FLASER."""
    out = []
    with open_text(path) as f:
        for number, line in enumerate(f, 1):
            t = line.split()
            if not t or t[0] != "FLASER":
                continue
            n = int(t[1])
            if len(t) != 2 + n + 6 + 3:
                sys.exit("%s:%d: FLASER with %d readings expects %d fields, found %d"
                         % (path, number, n, 2 + n + 9, len(t)))
            key = tuple(round(float(v), 2) for v in t[2:2 + n])
            pose = tuple(float(v) for v in t[2 + n:2 + n + 3])
            out.append((key, pose, t[-3], t[-1], number))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("raw")
    ap.add_argument("corrected")
    ap.add_argument("out")
    ap.add_argument("--stamp", choices=["ipc", "logger"], default="ipc")
    a = ap.parse_args()
    raw = flasers(a.raw)
    index = {}
    for i, r in enumerate(raw):
        index.setdefault(r[0], []).append(i)
    rows, ambiguous = [], 0
    for key, pose, _, _, line in flasers(a.corrected):
        hits = index.get(key)
        if not hits:
            sys.exit("%s:%d: this scan's readings are not in %s" % (a.corrected, line, a.raw))
        if len(hits) > 1:
            ambiguous += 1
            continue
        r = raw[hits[0]]
        stamp = r[2] if a.stamp == "ipc" else r[3]
        x, y, th = pose
        rows.append((float(stamp), stamp, x, y, th))
    rows.sort()
    with open(a.out, "w") as f:
        for _, stamp, x, y, th in rows:
            f.write("%s %.9f %.9f 0 0 0 %.17g %.17g\n" % (stamp, x, y, math.sin(th / 2), math.cos(th / 2)))
    print("%d corrected scans matched to raw scans, %d ambiguous left out" % (len(rows), ambiguous))


if __name__ == "__main__":
    main()
