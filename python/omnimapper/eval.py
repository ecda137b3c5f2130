"""Trajectory evaluation as ``omnimapper eval`` computes it (APE, RPE, KITTI
drift, Kuemmerle et al. relations).

``gt`` and ``est`` are file paths (any format ``eval`` reads: TUM, KITTI,
EuRoC, CARMEN, g2o, KAIST; ``.relations`` references) or N x 8 NumPy arrays
(t, x, y, z, qx, qy, qz, qw: TUM order, seconds and metres). The keyword
arguments are the ``eval`` command's flags with the same defaults: align
("se3", "sim3", "origin", "none"), delta, delta_unit ("frames", "m", "s"),
order ("fail", "skip", "reorder"), max_diff (s), align_first_n, all_pairs,
rel_tolerance, pairs_from_gt, format, gt_format, gt_times, est_times,
offset (s), interpolate, plot (a folder for the SVG plots).

With two paths the C++ side calls the CLI's own function (runner::evaluateFiles)
and both serialise the result with the same code, so evaluate() equals
``omnimapper eval --json`` exactly. What the readers noted (CARMEN stamps
spread, poses reordered) is issued as warnings, as the CLI prints it to stderr.
"""

import warnings

from ._core import _evaluate

__all__ = ["evaluate", "ape", "rpe"]


def _call(gt, est, options):
    report, details, notes = _evaluate(gt, est, **options)
    for note in notes:
        warnings.warn(note, stacklevel=3)
    return report, details


def evaluate(gt, est, **options):
    """The whole ``eval --json`` document as a dict: pairs, gt_poses, est_poses,
    ape, rpe, alignment, kitti_drift, options (or, for a .relations
    reference, {"relations": ...})."""
    return _call(gt, est, options)[0]


def _metric(report, details, name):
    out = dict(report[name])
    out.update(details[name])  # stamps, translation_errors, rotation_errors_deg
    out["alignment"] = report["alignment"]
    out["aligned"] = details["aligned"]
    out["reference"] = details["reference"]
    return out


def ape(gt, est, align="se3", **options):
    """Absolute pose error: the ``ape`` object of ``eval --json`` (rmse, mean,
    median, std, min, max, sse, pairs in metres; rot_deg in degrees) plus
    per-pose arrays (stamps, translation_errors, rotation_errors_deg), the
    alignment, and the associated poses (reference, aligned: N x 8)."""
    report, details = _call(gt, est, dict(options, align=align))
    return _metric(report, details, "ape")


def rpe(gt, est, delta=1.0, delta_unit="frames", align="se3", **options):
    """Relative pose error over ``delta`` (frames, m or s): the ``rpe``
    object of ``eval --json`` plus per-pair arrays as ape() gives them."""
    report, details = _call(gt, est, dict(options, delta=delta, delta_unit=delta_unit, align=align))
    return _metric(report, details, "rpe")
