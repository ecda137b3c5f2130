"""Measurement plugins written in Python, inside runs of the committed
odometry + GPS fixture."""

import numpy as np
import pytest

import omnimapper


class PyGps:
    """The gps plugin's factor, written in Python: a PositionFactor on the
    pose at each fix, sigma from the params."""

    def __init__(self, name, params):
        self.name = name
        self.sigma = params.get("sigma", 1.0)
        self.calls = []

    def start(self, ctx):
        self.calls.append("start")
        self.ctx = ctx
        assert ctx.dimension == 2 and ctx.plugin == self.name
        # The config's planar extrinsic [0, 0, 0] of the gps antenna, as T_base_sensor.
        np.testing.assert_array_equal(ctx.sensor_extrinsic("gps"), np.eye(4))
        assert ctx.sensor_extrinsic("no_such_sensor") is None

    def process(self, element, ctx):
        self.calls.append("process")
        fix = element.data
        key = ctx.get_symbol_at_time(element.stamp)
        ctx.add_position(key, [fix["x"], fix["y"]], sigmas=[self.sigma, self.sigma])

    def flush(self):
        self.calls.append("flush")

    def stop(self):
        self.calls.append("stop")


@pytest.fixture(scope="module")
def config_text(source_dir):
    return (source_dir / "configs/odometry_gps_2d.yaml").read_text()


@pytest.fixture(scope="module")
def base_dir(source_dir):
    return source_dir / "configs"


def with_gps_type(text, type_name):
    replaced = text.replace("- type: gps ", f"- type: {type_name} ")
    assert replaced != text
    return replaced


def test_python_gps_equals_the_builtin_gps(config_text, base_dir, tmp_path):
    builtin = omnimapper.run(yaml=config_text, base_dir=base_dir, output=tmp_path / "builtin")
    made = []

    def factory(name, params):
        made.append(PyGps(name, params))
        return made[-1]

    python = omnimapper.run(yaml=with_gps_type(config_text, "pygps"), base_dir=base_dir,
                            output=tmp_path / "python", plugins={"pygps": factory})
    assert python.factors_by_plugin["gps"] == builtin.factors_by_plugin["gps"] == 61
    assert python.factors == builtin.factors
    # The same factors in the same order: the same optimum, bit for bit.
    assert np.array_equal(python.trajectory, builtin.trajectory)
    assert python.final_chi2 == builtin.final_chi2
    calls = made[0].calls
    assert calls[0] == "start" and calls[-2:] == ["flush", "stop"]
    assert calls.count("process") == 61
    # After stop() the context refuses to be used.
    with pytest.raises(omnimapper.Error, match="after stop"):
        made[0].ctx.get_symbol_at_time(1.0)


class OdometryChain:
    """Between factors from consecutive odometry readings and one prior:
    the dead-reckoning graph without the odometry plugin."""

    needs_raw_data = True

    def __init__(self, name, params):
        self.previous = None

    def process(self, element, ctx):
        o = element.data
        pose = np.array([o["x"], o["y"], o["theta"]])
        key = ctx.get_symbol_at_time(element.stamp)
        if self.previous is None:
            ctx.add_prior(key, [2.0, -1.0, 0.5], sigmas=[1e-3] * 3)
        else:
            prev_key, prev = self.previous
            c, s = np.cos(prev[2]), np.sin(prev[2])
            d = pose[:2] - prev[:2]
            z = [c * d[0] + s * d[1], -s * d[0] + c * d[1], pose[2] - prev[2]]
            ctx.add_between(prev_key, key, z, information=np.diag([1e4, 1e4, 1e4]))
        self.previous = (key, pose)


def test_between_and_prior_factors(tmp_path, source_dir):
    data = source_dir / "configs/data/odometry_gps_2d"
    yaml = f"""
dataset: {{type: csv_log, path: {data}, params: {{sensors: [odometry]}}}}
plugins:
  - {{type: chain, name: chain, sensors: [odometry]}}
mapper: {{dimension: 2, anchor: {{mode: none}}}}
backend: {{mode: batch}}
clock: {{as_fast_as_possible: true}}
output: {{dir: {tmp_path}}}
"""
    summary = omnimapper.run(yaml=yaml, plugins={"chain": OdometryChain})
    assert summary.factors_by_plugin["chain"] == 601  # 1 prior + 600 between
    assert summary.poses == 601
    t = summary.trajectory
    np.testing.assert_allclose(t[0, 1:3], [2.0, -1.0], atol=1e-6)
    # Composing the relative odometry from the start pose is the ground truth's
    # start; the chain ends where dead reckoning ends (not at the origin).
    assert np.linalg.norm(t[-1, 1:3] - t[0, 1:3]) > 1.0


class Failing:
    def __init__(self, name, params):
        self.mode = params["mode"]

    def process(self, element, ctx):
        if self.mode == "raise":
            raise ValueError("boom")
        if self.mode == "interrupt":
            raise KeyboardInterrupt
        if self.mode == "bad_noise":
            ctx.add_prior(ctx.get_symbol_at_time(element.stamp), [0, 0, 0], sigmas=[1, 1])


def failing_yaml(config_text, mode, policy="fail"):
    text = with_gps_type(config_text, "failing")
    text = text.replace("      sigma: 0.5                # m, per axis", f"      mode: {mode}")
    return text + f"\nrun: {{element_errors: {policy}}}\n"


def test_exception_stops_the_run_with_its_message(config_text, base_dir, tmp_path):
    with pytest.raises(omnimapper.RunError, match=r"gps.csv:2: python plugin 'gps': process: "
                                                  r"ValueError: boom") as e:
        omnimapper.run(yaml=failing_yaml(config_text, "raise"), base_dir=base_dir,
                       output=tmp_path, plugins={"failing": Failing})
    assert not e.value.summary.ok
    assert (tmp_path / "trajectory.tum").exists()  # outputs are still written


def test_skip_policy_counts_plugin_errors(config_text, base_dir, tmp_path):
    summary = omnimapper.run(yaml=failing_yaml(config_text, "bad_noise", "skip"),
                             base_dir=base_dir, output=tmp_path, plugins={"failing": Failing})
    assert summary.ok
    assert summary.element_errors == 61
    assert "gps" not in summary.factors_by_plugin


def test_keyboard_interrupt_stops_and_is_raised(config_text, base_dir, tmp_path):
    with pytest.raises(KeyboardInterrupt):
        omnimapper.run(yaml=failing_yaml(config_text, "interrupt"), base_dir=base_dir,
                       output=tmp_path, plugins={"failing": Failing})
    assert (tmp_path / "trajectory.tum").exists()


def test_registered_types_and_factory_errors(config_text, base_dir, tmp_path):
    omnimapper.register_plugin("pygps", PyGps)
    try:
        summary = omnimapper.run(yaml=with_gps_type(config_text, "pygps"), base_dir=base_dir,
                                 output=tmp_path / "a")
        assert summary.factors_by_plugin["gps"] == 61
    finally:
        omnimapper.unregister_plugin("pygps")
    with pytest.raises(omnimapper.Error, match="pygps"):  # no longer known
        omnimapper.run(yaml=with_gps_type(config_text, "pygps"), base_dir=base_dir,
                       output=tmp_path / "b")
    with pytest.raises(omnimapper.Error, match="no process"):
        omnimapper.run(yaml=with_gps_type(config_text, "empty"), base_dir=base_dir,
                       output=tmp_path / "c", plugins={"empty": lambda name, params: object()})
    with pytest.raises(omnimapper.Error, match="already registered|gps"):
        omnimapper.run(yaml=config_text, base_dir=base_dir, output=tmp_path / "d",
                       plugins={"gps": PyGps})
