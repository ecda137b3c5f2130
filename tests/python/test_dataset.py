"""omnimapper.read and omnimapper.eval on the shared public datasets
(../shared/data, OMNIMAPPER_DATA): laser scans, RGB-D frames, a CARMEN
reference."""

import numpy as np
import pytest

import omnimapper


def test_carmen_laser_scans(data_dir):
    log = data_dir / "laser2d/radish_corrected/intel-corrected.log.gz"
    reader = omnimapper.read("carmen", log, error_policy="reorder")
    scans = []
    for e in reader:
        if e.kind == "laser_scan":
            scans.append(e)
        if len(scans) == 20:
            break
    assert len(scans) == 20
    s = scans[0].data
    assert s["ranges"].dtype == np.float32 and s["ranges"].ndim == 1
    assert len(s["ranges"]) == len(s["angles"]) == len(s["valid"]) == 180
    assert not s["ranges"].flags.writeable  # a view of the shared, immutable scan
    assert 0 < np.count_nonzero(s["valid"]) <= 180
    assert s["max_range"] > 0
    assert s["odometry_pose"].shape == (3,)


def test_rgbd_frames(data_dir):
    folder = data_dir / "rgbd/icl_livingroom1_micro"
    if "redwood" not in omnimapper.plugin_types()["dataset"]:
        pytest.fail("the redwood reader is not registered")
    reader = omnimapper.read("redwood", folder, trajectory="livingroom1-traj.txt", fx=525.0,
                             fy=525.0, cx=319.5, cy=239.5)
    e = next(iter(reader))
    assert e.kind == "rgbd"
    depth = e.data["depth"]
    assert depth.dtype == np.float32 and depth.ndim == 2
    assert np.nanmax(depth) > 0.1
    color = e.data["color"]
    assert color.shape == depth.shape + (3,) and color.dtype == np.uint8
    assert e.data["intrinsics"]["fx"] > 0


def test_eval_against_a_carmen_reference_equals_cli(data_dir, cli_json, tmp_path):
    log = data_dir / "laser2d/radish_corrected/intel-corrected.log.gz"
    poses = [(e.stamp.seconds, e.data["x"], e.data["y"], e.data["theta"])
             for e in omnimapper.read("carmen", log, error_policy="reorder",
                                      sensors="flaser_odom")]
    assert len(poses) > 100
    # A perturbed estimate: the reference's poses with a slow drift in x.
    rows = []
    for i, (t, x, y, th) in enumerate(poses):
        rows.append([t, x + 1e-4 * i, y, 0, 0, 0, np.sin(th / 2), np.cos(th / 2)])
    est = tmp_path / "est.tum"
    np.savetxt(est, np.array(rows), fmt="%.9f")
    cli = cli_json("eval", "--json", "--order", "reorder", log, est)
    assert omnimapper.eval.evaluate(log, est, order="reorder") == cli
    assert cli["ape"]["rmse"] > 0.001
