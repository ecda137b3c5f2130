#!/usr/bin/env python3
"""Builds the seed corpus of the fuzz targets (tests/fuzz/fuzz_targets.h).

    make_corpus.py --seeds OUT          the small self-made seeds (committed as tests/fuzz/seeds/)
    make_corpus.py --data DATA OUT      seeds from head slices of the real files in DATA
                                        (../shared/data), written at run time by scripts/fuzz.sh
                                        and never committed

OUT/<target>/<name> is one input. A reader's input is its folder's files
joined by the separator line "@@@@" in the order fuzz_targets.h's entries
write them (reader_targets.cpp). Images are tiny PNGs made here (4x4 pixels),
since a real 640x480 frame would make every fuzz iteration slow.
"""
import argparse
import gzip
import os
import struct
import sys
import zlib

SEP = b"\n@@@@\n"


def join(*parts):
    return SEP.join(p if isinstance(p, bytes) else p.encode() for p in parts)


def png(width, height, depth16):
    """A grey 16-bit (depth) or RGB 8-bit (colour) PNG with a gradient."""
    rows = b""
    for v in range(height):
        rows += b"\x00"  # filter type none
        for u in range(width):
            if depth16:
                rows += struct.pack(">H", 1000 + 250 * (u + v * width))
            else:
                rows += bytes(((40 * u) % 256, (40 * v) % 256, 128))
    ihdr = struct.pack(">IIBBBBB", width, height, 16 if depth16 else 8, 0 if depth16 else 2, 0, 0, 0)

    def chunk(kind, data):
        return (struct.pack(">I", len(data)) + kind + data +
                struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))

    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(rows)) +
            chunk(b"IEND", b""))


DEPTH = png(4, 4, True)
COLOUR = png(4, 4, False)
IDENTITY_4X4 = "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n"
KAIST_T0 = 1544582648000000000


def ns(ms):
    return str(KAIST_T0 + ms * 1000000)


def pcd(points):
    head = ("# .PCD v0.7\nVERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\nTYPE F F F F\n"
            "COUNT 1 1 1 1\nWIDTH %d\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS %d\nDATA ascii\n"
            % (len(points), len(points)))
    return head + "".join("%g %g %g %g\n" % p for p in points)


def kitti_bin(points):
    return b"".join(struct.pack("<ffff", *p) for p in points)


def self_made():
    """{target: {name: bytes}} of small valid inputs."""
    s = {}
    carmen = "".join(
        "ODOM %.2f 0 0 0.5 0 0 %.2f host %.2f\n" % (0.05 * i, 0.1 * i, 0.1 * i) for i in range(5))
    carmen += "FLASER 5 1 1.5 2 2.5 3 0.1 0 0 0.1 0 0 0.45 host 0.45\n"
    carmen += "FLASER 5 1.1 1.6 2.1 2.6 3.1 0.2 0 0 0.2 0 0 0.55 host 0.55\n"
    s["carmen"] = {"odom_flaser.clf": join(carmen, "0.0 0 0 0 0 0 0 1\n")}
    s["tum_rgbd"] = {"one_pair": join("# colour\n1.000 rgb/1.png\n", "# depth\n1.005 depth/1.png\n",
                                      COLOUR, DEPTH, "1.001 0.1 9.8 0.2\n",
                                      "1.0 0 0 0 0 0 0 1\n1.1 0.1 0 0 0 0 0 1\n")}
    s["pcd_sequence"] = {"two_clouds": join(pcd([(1, 2, 3, 4), (5, 6, 7, 8)]),
                                            pcd([(1.1, 2, 3, 4), (5.1, 6, 7, 8)]),
                                            "1.0 0 0 0 0 0 0 1\n2.0 0.1 0 0 0 0 0 1\n")}
    stamps = "".join(ns(10 * k) + ",encoder\n" for k in range(4))
    stamps += ns(31) + ",imu\n" + ns(32) + ",fog\n" + ns(33) + ",altimeter\n" + ns(34) + ",gps\n"
    stamps += ns(35) + ",vrs\n" + ns(36) + ",velodyne_left\n"
    encoder = "".join("%s,%d,%d\n" % (ns(10 * k), 100 * k, 110 * k) for k in range(4))
    s["kaist"] = {"all_sensors": join(
        stamps, encoder,
        "Encoder\nEncoder resolution: 4096\nEncoder left wheel diameter: 0.65\n"
        "Encoder right wheel diameter: 0.65\nEncoder wheel base: 1.5\n",
        ns(31) + ",0,0,0,1,0,0,0,0.01,-0.02,0.3,0.1,0.2,9.81,0.5,0.6,0.7\n",
        ns(32) + ",0.0001,-0.0002,0.0003\n", ns(33) + ",31.25\n",
        ns(34) + ",37.5,127.0,20.0,0.25,0,0,0,0.36,0,0,0,1\n",
        ns(35) + ",37.5,127.0,332997.1,4140823.2,20.0,4,12,0.8,0.02,0.03,0.05,1,0,0,0,A\n",
        ns(36) + "\n", kitti_bin([(1, 2, 3, 0.5), (4, 5, 6, 0.25)]),
        "VLP\nRPY, R, T\nRPY: 0 0 0\nR: 1 0 0 0 1 0 0 0 1\nT: 0.8 0 1.7\n",
        ns(0) + ",1,0,0,332997.1,0,1,0,4140823.9,0,0,1,19.5\n" +
        ns(30) + ",1,0,0,332997.5,0,1,0,4140823.9,0,0,1,19.5\n",
        "IMU\nfields\nR: 1 0 0 0 1 0 0 0 1\nT: -0.07 0 1.7\n")}
    s["csv_log"] = {"odometry_gps": join("t,x,y,theta\n0.0,0,0,0\n0.1,0.1,0,0.01\n0.2,0.2,0,0.02\n",
                                         "t,x,y\n0.05,0.05,0\n# a comment line\n0.15,0.15,0.01\n",
                                         "0.0 0 0 0 0 0 0 1\n0.2 0.2 0 0 0 0 0 1\n")}
    s["kitti_velodyne"] = {"two_scans": join(
        kitti_bin([(1, 2, 3, 0.5), (4, 5, 6, 0.25)]), kitti_bin([(1.1, 2, 3, 0.5)]),
        "0.0\n0.1\n", "Tr: 1 0 0 0 0 1 0 0 0 0 1 0\n",
        "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0.1 0 1 0 0 0 0 1 0\n")}
    s["seven_scenes"] = {"two_frames": join(DEPTH, COLOUR, IDENTITY_4X4, DEPTH, COLOUR,
                                            IDENTITY_4X4)}
    s["redwood"] = {"two_frames": join(DEPTH, COLOUR,
                                       "0 0 1\n" + IDENTITY_4X4 + "1 1 2\n" + IDENTITY_4X4,
                                       DEPTH, COLOUR)}
    imu = "#timestamp [ns],w_x,w_y,w_z,a_x,a_y,a_z\n" + "".join(
        "%d,0.01,0.02,0.03,9.2,0.3,-3.1\n" % (1403715523912140000 + 5000000 * i) for i in range(4))
    gt = "#timestamp,p_x,p_y,p_z,q_w,q_x,q_y,q_z,v_x,v_y,v_z,bw_x,bw_y,bw_z,ba_x,ba_y,ba_z\n" + "".join(
        "%d,0.5,2.0,0.9,1,0,0,0,0,0,0,0,0,0,0,0,0\n" % (1403715523912140000 + 5000000 * i)
        for i in range(3))
    yaml = ("%YAML:1.0\nT_BS:\n  cols: 4\n  rows: 4\n  data: [1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0,"
            " 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0]\nrate_hz: 200\n"
            "gyroscope_noise_density: 1.7e-04\ngyroscope_random_walk: 1.9e-05\n"
            "accelerometer_noise_density: 2.0e-3\naccelerometer_random_walk: 3.0e-3\n")
    s["euroc"] = {"imu_gt": join(imu, gt, yaml)}
    g2o2d = ("VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 0 0\nVERTEX_SE2 2 2 0 0.1\n"
             "EDGE_SE2 0 1 1 0 0 100 0 0 100 0 1000\nEDGE_SE2 1 2 1 0 0.1 100 0 0 100 0 1000\n"
             "EDGE_SE2 0 2 2 0 0.1 50 0 0 50 0 500\nFIX 0\n")
    g2o3d = ("VERTEX_SE3:QUAT 0 0 0 0 0 0 0 1\nVERTEX_SE3:QUAT 1 1 0 0 0 0 0 1\n"
             "EDGE_SE3:QUAT 0 1 1 0 0 0 0 0 1 " + " ".join(
                 ("100" if i == j else "0") for i in range(6) for j in range(i, 6)) + "\n")
    toro = ("VERTEX2 0 0 0 0\nVERTEX2 1 1 0 0\nEDGE2 0 1 1 0 0 100 0 100 1000 0 0\n")
    s["g2o_reader"] = {"triangle_2d.g2o": g2o2d.encode()}
    s["graph_file"] = {"triangle_2d.g2o": g2o2d.encode(), "pair_3d.g2o": g2o3d.encode(),
                       "pair.graph": toro.encode()}
    s["trajectory_file"] = {"tum.txt": b"# t x y z qx qy qz qw\n1.0 0 0 0 0 0 0 1\n"
                                       b"1.1 0.1 0 0 0 0 0 1\n",
                            "kitti.txt": b"1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0.1 0 1 0 0 0 0 1 0\n"}
    s["config"] = {"odometry.yaml": b"dataset:\n  type: csv_log\n  path: data\n"
                                    b"  params: {sensors: [odometry]}\n"
                                    b"plugins:\n  - type: odometry\n    name: odom\n"
                                    b"    sensors: [odometry]\n    params: {pose_period: 1.0}\n"
                                    b"mapper:\n  dimension: 2\n  anchor: {mode: prior}\n"
                                    b"clock:\n  as_fast_as_possible: true\n"
                                    b"output:\n  dir: out\n"
                                    b"  plugins:\n    - {type: trajectory, name: trajectory}\n"}
    return s


def head_lines(path, n):
    opener = gzip.open if path.endswith(".gz") else open
    with opener(path, "rb") as f:
        return b"".join(line for _, line in zip(range(n), f))


def head_bytes(path, n):
    with open(path, "rb") as f:
        return f.read(n)


def ascii_pcd_slice(path, points):
    """The header and the first `points` points of an ASCII PCD, counts fixed; None if binary."""
    lines = head_lines(path, 400).split(b"\n")
    for i, line in enumerate(lines):
        if line.startswith(b"DATA"):
            if b"ascii" not in line:
                return None
            data = [l for l in lines[i + 1:] if l.strip()][:points]
            head = []
            for h in lines[:i + 1]:
                if h.startswith(b"WIDTH") or h.startswith(b"POINTS"):
                    h = h.split(b" ")[0] + b" %d" % len(data)
                elif h.startswith(b"HEIGHT"):
                    h = b"HEIGHT 1"
                head.append(h)
            return b"\n".join(head + data) + b"\n"
    return None


def from_data(data):
    """{target: {name: bytes}} from head slices of the real files in `data`."""
    j = lambda *p: os.path.join(data, *p)
    exists = lambda *p: os.path.exists(j(*p))
    s = {t: {} for t in self_made()}
    for log in ("intel-corrected.log.gz", "csail-corrected.log.gz"):
        if exists("laser2d", "radish_corrected", log):
            s["carmen"][log + ".head"] = head_lines(j("laser2d", "radish_corrected", log), 300)
    for name in sorted(os.listdir(j("posegraph"))) if exists("posegraph") else []:
        if name.endswith((".g2o", ".graph")):
            s["graph_file"][name + ".head"] = head_lines(j("posegraph", name), 60)
            s["g2o_reader"][name + ".head"] = head_lines(j("posegraph", name), 60)
    for name in ("w100.graph", "example.graph", "sphere2500.txt", "pose3example.txt",
                 "noisyToyGraph.txt"):
        if exists("posegraph", "gtsam", name):
            s["graph_file"][name + ".head"] = head_lines(j("posegraph", "gtsam", name), 60)
    for name in sorted(os.listdir(j("trajectories"))) if exists("trajectories") else []:
        if name.endswith((".txt", ".csv")):
            s["trajectory_file"][name + ".head"] = head_lines(j("trajectories", name), 40)
    euroc = j("imu", "euroc_v102_imu_gt_40s", "mav0")
    if os.path.isdir(euroc):
        s["euroc"]["v102.head"] = join(head_lines(os.path.join(euroc, "imu0", "data.csv"), 40),
                                       head_lines(os.path.join(euroc, "gt0", "data.csv"), 10),
                                       head_bytes(os.path.join(euroc, "gt0", "sensor.yaml"), 4096))
        s["trajectory_file"]["euroc_gt.head"] = head_lines(os.path.join(euroc, "gt0", "data.csv"), 20)
    kitti = j("lidar3d", "kitti00_velodyne_80_100")
    if os.path.isdir(kitti):
        s["kitti_velodyne"]["kitti00.head"] = join(
            head_bytes(os.path.join(kitti, "velodyne", "000080.bin"), 64 * 16),
            head_bytes(os.path.join(kitti, "velodyne", "000081.bin"), 64 * 16),
            head_lines(os.path.join(kitti, "times.txt"), 2),
            head_bytes(os.path.join(kitti, "calib.txt"), 4096),
            head_lines(os.path.join(kitti, "sova_poses", "80.txt"), 1) +
            head_lines(os.path.join(kitti, "sova_poses", "81.txt"), 1))
    for folder in ("pcl", "lidar_pair_gicp", "pcl_grabber_sequence"):
        d = j("pointclouds", folder)
        for name in sorted(os.listdir(d)) if os.path.isdir(d) else []:
            if not name.endswith(".pcd"):
                continue
            cloud = ascii_pcd_slice(os.path.join(d, name), 30)
            if cloud is None:
                cloud = head_bytes(os.path.join(d, name), 2048)
            s["pcd_sequence"][name + ".head"] = join(cloud, cloud)
    scenes = j("rgbd", "7scenes_redkitchen_0_59", "data")
    if os.path.isdir(scenes):
        pose = lambda i: head_bytes(os.path.join(scenes, "frame-%06d.pose.txt" % i), 4096)
        s["seven_scenes"]["redkitchen_poses"] = join(DEPTH, COLOUR, pose(0), DEPTH, COLOUR, pose(1))
    icl = j("rgbd", "icl_livingroom1_micro", "livingroom1-traj.txt")
    if os.path.exists(icl):
        s["redwood"]["livingroom1_traj"] = join(DEPTH, COLOUR, head_lines(icl, 10), DEPTH, COLOUR)
    for name in ("freiburg1_xyz-groundtruth.txt",):
        if exists("trajectories", name):
            s["tum_rgbd"]["fr1_xyz_gt"] = join("1305031102.175304 rgb/1.png\n",
                                               "1305031102.160407 depth/1.png\n", COLOUR, DEPTH,
                                               "1305031102.17 0.1 9.8 0.2\n",
                                               head_lines(j("trajectories", name), 20))
    configs = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "configs")
    for name in sorted(os.listdir(configs)) if os.path.isdir(configs) else []:
        if name.endswith(".yaml"):
            s["config"][name] = head_bytes(os.path.join(configs, name), 16384)
    return s


def write(corpus, out):
    count = 0
    for target, inputs in corpus.items():
        os.makedirs(os.path.join(out, target), exist_ok=True)
        for name, data in inputs.items():
            with open(os.path.join(out, target, name), "wb") as f:
                f.write(data)
            count += 1
    return count


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", action="store_true", help="write the self-made seeds")
    ap.add_argument("--data", help="the shared data folder to slice")
    ap.add_argument("out")
    a = ap.parse_args()
    if not a.seeds and not a.data:
        ap.error("give --seeds or --data DATA")
    n = write(self_made(), a.out) if a.seeds else 0
    if a.data:
        n += write(from_data(a.data), a.out)
    print("make_corpus: %d inputs in %s" % (n, a.out))


if __name__ == "__main__":
    sys.exit(main())
