#!/usr/bin/env python3
"""Renders a binary PLY mesh (tsdf_mesh's OUT/mesh.ply) to a PNG, headless.

A small software renderer for the docs picture, numpy only: vertex normals
from the faces, Lambert shading times the vertex colour, perspective
projection from a camera that looks at the mesh's centre from a chosen
direction, and a z-buffer over vertex splats (the mesh is dense: one vertex
per voxel, so splatting each vertex over a few pixels covers the surface).

  python3 scripts/render_mesh.py OUT/mesh.ply docs/images/icl_mesh.png \
      [--width 800 --height 600 --azimuth 180 --elevation 25 --distance 2 --splat 3]
"""
import argparse
import struct
import sys
import zlib

import numpy as np


def read_ply(path):
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode("ascii").splitlines()
    if "format binary_little_endian 1.0" not in header:
        sys.exit(f"{path}: not a binary_little_endian PLY")
    nv = nf = 0
    props = []
    element = None
    for line in header:
        w = line.split()
        if w[:2] == ["element", "vertex"]:
            nv, element = int(w[2]), "vertex"
        elif w[:2] == ["element", "face"]:
            nf, element = int(w[2]), "face"
        elif w[0] == "property" and element == "vertex":
            props.append((w[2], w[1]))
    types = {"float": "<f4", "uchar": "u1", "double": "<f8"}
    vdt = np.dtype([(n, types[t]) for n, t in props])
    v = np.frombuffer(data, dtype=vdt, count=nv, offset=end)
    xyz = np.stack([v["x"], v["y"], v["z"]], axis=1).astype(np.float64)
    if "red" in vdt.names:
        rgb = np.stack([v["red"], v["green"], v["blue"]], axis=1).astype(np.float64) / 255.0
    else:
        rgb = np.full((nv, 3), 0.8)
    fdt = np.dtype([("n", "u1"), ("i", "<i4", 3)])
    faces = np.frombuffer(data, dtype=fdt, count=nf, offset=end + nv * vdt.itemsize)
    if nf and not np.all(faces["n"] == 3):
        sys.exit(f"{path}: only triangle faces are supported")
    return xyz, rgb, faces["i"].astype(np.int64)


def write_png(path, img):
    h, w, _ = img.shape
    raw = b"".join(b"\x00" + img[y].tobytes() for y in range(h))

    def chunk(tag, payload):
        body = tag + payload
        return struct.pack(">I", len(payload)) + body + struct.pack(">I", zlib.crc32(body))

    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
    with open(path, "wb") as f:
        f.write(png)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("mesh")
    ap.add_argument("png")
    ap.add_argument("--width", type=int, default=800)
    ap.add_argument("--height", type=int, default=600)
    ap.add_argument("--azimuth", type=float, default=180.0, help="deg, about the up axis")
    ap.add_argument("--elevation", type=float, default=25.0, help="deg above the horizon")
    ap.add_argument("--distance", type=float, default=2.0, help="x the mesh's radius")
    ap.add_argument("--up", default="-y", help="world up axis: x, y, z, -x, -y, -z (camera frames: -y)")
    ap.add_argument("--splat", type=int, default=3, help="pixels per vertex splat")
    a = ap.parse_args()

    xyz, rgb, tri = read_ply(a.mesh)
    if len(xyz) == 0:
        sys.exit(f"{a.mesh}: no vertices")
    normals = np.zeros_like(xyz)
    if len(tri):
        fn = np.cross(xyz[tri[:, 1]] - xyz[tri[:, 0]], xyz[tri[:, 2]] - xyz[tri[:, 0]])
        for k in range(3):
            np.add.at(normals, tri[:, k], fn)
    normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-12)

    axis = {"x": 0, "y": 1, "z": 2}[a.up[-1]]
    up = np.zeros(3)
    up[axis] = -1.0 if a.up.startswith("-") else 1.0
    centre = np.median(xyz, axis=0)
    radius = np.percentile(np.linalg.norm(xyz - centre, axis=1), 95)
    # A horizontal basis orthogonal to `up`.
    h1 = np.cross(up, [1.0, 0.0, 0.0] if axis != 0 else [0.0, 1.0, 0.0])
    h1 /= np.linalg.norm(h1)
    h2 = np.cross(up, h1)
    az, el = np.radians(a.azimuth), np.radians(a.elevation)
    direction = np.cos(el) * (np.cos(az) * h1 + np.sin(az) * h2) + np.sin(el) * up
    eye = centre + a.distance * radius * direction
    fwd = (centre - eye) / np.linalg.norm(centre - eye)
    right = np.cross(fwd, up)
    right /= np.linalg.norm(right)
    down = np.cross(fwd, right)
    R = np.stack([right, down, fwd])  # world -> camera rows
    pc = (xyz - eye) @ R.T
    f = 0.9 * a.width
    keep = pc[:, 2] > 1e-3
    u = f * pc[keep, 0] / pc[keep, 2] + a.width / 2
    v = f * pc[keep, 1] / pc[keep, 2] + a.height / 2
    z = pc[keep, 2]
    light = -fwd + 0.5 * up
    light /= np.linalg.norm(light)
    shade = 0.35 + 0.65 * np.abs(normals[keep] @ light)
    col = np.clip(rgb[keep] * shade[:, None], 0.0, 1.0)

    img = np.full((a.height, a.width, 3), 255, dtype=np.uint8)
    zbuf = np.full((a.height, a.width), np.inf)
    order = np.argsort(-z)  # far first: nearer splats overwrite
    for du in range(a.splat):
        for dv in range(a.splat):
            iu = (u[order] + du).astype(np.int64)
            iv = (v[order] + dv).astype(np.int64)
            ok = (iu >= 0) & (iv >= 0) & (iu < a.width) & (iv < a.height)
            iu, iv, zz, cc = iu[ok], iv[ok], z[order][ok], col[order][ok]
            closer = zz <= zbuf[iv, iu]
            zbuf[iv[closer], iu[closer]] = zz[closer]
            img[iv[closer], iu[closer]] = (255 * cc[closer]).astype(np.uint8)
    write_png(a.png, img)
    print(f"{a.png}: {a.width}x{a.height}, {len(xyz)} vertices, {len(tri)} triangles")


if __name__ == "__main__":
    main()
