"""omnimapper.read over the committed csv_log fixture."""

import pytest

import omnimapper


@pytest.fixture(scope="module")
def folder(source_dir):
    return source_dir / "configs/data/odometry_gps_2d"


def test_iterates_every_element_in_time_order(folder):
    reader = omnimapper.read("csv_log", folder)
    assert sorted(reader.sensors) == ["gps", "odometry"]
    elements = list(reader)
    assert len(elements) == 601 + 61
    stamps = [e.stamp for e in elements]
    assert stamps == sorted(stamps)
    assert [e.id for e in elements] == list(range(len(elements)))
    odom = [e for e in elements if e.sensor == "odometry"]
    assert len(odom) == 601
    first = odom[1]
    assert first.kind == "numeric"
    assert first.stamp == omnimapper.Timestamp(100_000_000)
    assert first.data == {"x": 0.099440772, "y": 0.005364315, "theta": 0.005047808}
    assert first.location.endswith("odometry.csv:3")


def test_window_lazy_and_per_sensor_cursor(folder):
    window = list(omnimapper.read("csv_log", folder, start=1.0, end=2.0))
    assert len(window) == 11 + 2
    assert all(1.0 <= e.stamp.seconds <= 2.0 for e in window)
    lazy = omnimapper.read("csv_log", folder, lazy=True)
    e = next(iter(lazy))
    assert not e.has_raw and e.data is None and e.kind == "none"
    loaded = lazy.load(e)
    assert loaded.kind == "numeric" and loaded.data is not None
    per_sensor = omnimapper.read("csv_log", folder)
    gps = [per_sensor.next("gps") for _ in range(3)]
    assert [g.stamp.seconds for g in gps] == [0.0, 1.0, 2.0]


def test_reader_params_and_errors(folder):
    only_gps = list(omnimapper.read("csv_log", folder, sensors=["gps"]))
    assert {e.sensor for e in only_gps} == {"gps"} and len(only_gps) == 61
    with pytest.raises(omnimapper.Error, match="csv_log"):  # lists the known types
        omnimapper.read("no_such_reader", folder)
    with pytest.raises(omnimapper.Error, match="bogus"):
        omnimapper.read("csv_log", folder, bogus=1)
    assert "csv_log" in omnimapper.plugin_types()["dataset"]


def test_timestamps_and_keys():
    assert omnimapper.Timestamp.from_seconds(12.345678901).ns == 12_345_678_901
    # A double holds a Unix-epoch stamp to a few hundred nanoseconds (docs/python.md).
    assert abs(omnimapper.Timestamp.from_seconds(1305031102.175304).ns - 1305031102175304000) < 500
    assert omnimapper.Timestamp(5) < omnimapper.Timestamp(6)
    assert {omnimapper.Key("x", 3): 1}[omnimapper.Key("x", 3)] == 1
    assert str(omnimapper.Key("x", 3)) == "x3"
