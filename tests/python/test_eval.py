"""omnimapper.eval against `omnimapper eval --json`, from files and arrays."""

import math

import numpy as np
import pytest

import omnimapper


@pytest.fixture(scope="module")
def files(tmp_path_factory, source_dir, cli):
    """(ground truth, an odometry-only estimate written by `omnimapper run`)."""
    out = tmp_path_factory.mktemp("odometry_2d")
    cli("run", "-q", source_dir / "configs/odometry_2d.yaml", "--output", out)
    return (str(source_dir / "configs/data/odometry_gps_2d/ground_truth.tum"),
            str(out / "trajectory.tum"))


CASES = [
    ([], {}),
    (["--align", "sim3", "--delta", "2", "--delta-unit", "m"],
     dict(align="sim3", delta=2.0, delta_unit="m")),
    (["--align", "none", "--all-pairs", "--delta", "1", "--delta-unit", "s"],
     dict(align="none", all_pairs=True, delta=1.0, delta_unit="s")),
    (["--align", "origin", "--max-diff", "0.001", "--align-first-n", "5"],
     dict(align="origin", max_diff=0.001, align_first_n=5)),
]


@pytest.mark.parametrize("flags,kwargs", CASES)
def test_evaluate_equals_cli(files, cli_json, flags, kwargs):
    gt, est = files
    cli = cli_json("eval", "--json", *flags, gt, est)
    assert omnimapper.eval.evaluate(gt, est, **kwargs) == cli


def test_ape_and_rpe_are_the_cli_objects(files, cli_json):
    gt, est = files
    cli = cli_json("eval", "--json", "--delta", "5", gt, est)
    ape = omnimapper.eval.ape(gt, est, align="se3")
    rpe = omnimapper.eval.rpe(gt, est, delta=5)
    for key, value in cli["ape"].items():
        assert ape[key] == value, key
    for key, value in cli["rpe"].items():
        assert rpe[key] == value, key
    # The per-pose errors are the ones the statistics summarise.
    e = ape["translation_errors"]
    assert len(e) == cli["pairs"] == ape["aligned"].shape[0]
    assert math.isclose(math.sqrt(np.mean(e ** 2)), cli["ape"]["rmse"], rel_tol=1e-12)
    assert math.isclose(np.max(rpe["rotation_errors_deg"]), cli["rpe"]["rot_deg"]["max"],
                        rel_tol=1e-12)
    assert cli["ape"]["rmse"] > 0.01  # dead reckoning drifts: a real error, not zero


def test_arrays_equal_files(files):
    gt, est = files
    from_files = omnimapper.eval.evaluate(gt, est, align="sim3")
    gt_a, est_a = np.loadtxt(gt), np.loadtxt(est)
    assert omnimapper.eval.evaluate(gt_a, est_a, align="sim3") == from_files
    assert omnimapper.eval.evaluate(gt, est_a, align="sim3") == from_files
    # An array evaluated against itself has no error.
    self_ape = omnimapper.eval.ape(gt_a, gt_a)
    assert self_ape["rmse"] == 0.0 and self_ape["pairs"] == len(gt_a)


def test_bad_input_is_an_error(files, tmp_path):
    gt, est = files
    with pytest.raises(omnimapper.Error, match="N x 8"):
        omnimapper.eval.ape(gt, np.zeros((4, 7)))
    backwards = np.loadtxt(est)[::-1].copy()
    with pytest.raises(omnimapper.Error, match="est"):
        omnimapper.eval.ape(gt, backwards)
    with pytest.raises(omnimapper.Error, match="bogus"):
        omnimapper.eval.ape(gt, est, align="bogus")
    with pytest.raises(omnimapper.Error, match="nowhere.tum"):
        omnimapper.eval.evaluate(gt, tmp_path / "nowhere.tum")


def test_plots_are_written(files, tmp_path):
    gt, est = files
    omnimapper.eval.evaluate(gt, est, plot=tmp_path / "plots")
    assert (tmp_path / "plots/ape_translation.svg").stat().st_size > 0
