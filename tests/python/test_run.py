"""omnimapper.run against `omnimapper run` on the committed odometry + GPS fixture."""

import numpy as np
import pytest

import omnimapper


@pytest.fixture(scope="module")
def config(source_dir):
    return source_dir / "configs/odometry_gps_2d.yaml"


@pytest.fixture(scope="module")
def runs(config, cli, tmp_path_factory):
    """(the Python summary, the Python output folder, the CLI's output folder)."""
    py_out = tmp_path_factory.mktemp("py")
    cli_out = tmp_path_factory.mktemp("cli")
    summary = omnimapper.run(config, output=py_out)
    cli("run", "-q", config, "--output", cli_out)
    return summary, py_out, cli_out


def test_outputs_equal_the_cli_run(runs):
    summary, py_out, cli_out = runs
    assert summary.ok and summary.status == ""
    for name in ("trajectory.tum", "graph.g2o"):
        assert (py_out / name).read_bytes() == (cli_out / name).read_bytes(), name


def test_summary_fields(runs, source_dir):
    summary, py_out, _ = runs
    fixes = len((source_dir / "configs/data/odometry_gps_2d/gps.csv").read_text().splitlines()) - 1
    assert summary.factors_by_plugin["gps"] == fixes == 61
    assert summary.elements_read == 601 + 61
    assert summary.output_dir == str(py_out)
    assert summary.factors >= sum(summary.factors_by_plugin.values())
    assert "poses" in str(summary)


def test_trajectory_is_the_written_file(runs):
    summary, py_out, _ = runs
    t = summary.trajectory
    assert t.shape == (summary.poses, 8)
    np.testing.assert_allclose(t, np.loadtxt(py_out / "trajectory.tum"), rtol=0, atol=1e-8)
    assert np.all(np.diff(t[:, 0]) > 0)


def test_history_ends_with_the_final_batch(runs):
    summary, _, _ = runs
    h = summary.history
    assert len(h) >= 1
    assert h["batch"][-1]
    assert h["chi2"][-1] == summary.final_chi2
    assert h["poses"][-1] == summary.poses
    assert np.all(np.diff(h["wall_s"]) >= 0)
    assert h.dtype.names == ("stamp_s", "wall_s", "update_ms", "chi2", "iterations", "poses",
                             "batch")


def test_yaml_text_window_and_progress(config, tmp_path):
    reports = []
    summary = omnimapper.run(yaml=config.read_text(), base_dir=config.parent,
                             output=tmp_path, start=0.0, end=10.0, progress=reports.append)
    assert summary.dataset_time[1].seconds <= 10.0
    assert summary.elements_read == 101 + 11  # odometry at 10 Hz, GPS at 1 Hz, t in [0, 10]
    assert reports and reports[-1]["done"]
    assert reports[-1]["elements"] == summary.elements_read


def test_config_errors_name_the_key(tmp_path, config):
    bad = tmp_path / "bad.yaml"
    bad.write_text(config.read_text().replace("mode: batch", "mood: batch"))
    with pytest.raises(omnimapper.Error, match=r"bad.yaml:\d+.*mood"):
        omnimapper.run(bad, output=tmp_path / "out")
    with pytest.raises(omnimapper.Error, match="exactly one"):
        omnimapper.run(bad, yaml="dataset: {}")
