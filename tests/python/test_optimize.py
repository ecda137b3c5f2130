"""omnimapper.optimize / read_graph against `omnimapper optimize --json`."""

import numpy as np
import pytest

import omnimapper

# Wall-clock times differ between any two runs; every other key must be equal.
TIMES = {"time_s", "total_time_s", "update_latency_ms"}


@pytest.fixture
def graph(source_dir):
    return str(source_dir / "configs/data/g2o_backend_only/synthetic_2d.g2o")


def assert_same_report(py, cli):
    compared = [k for k in cli if k not in TIMES]
    assert compared, "the CLI printed no comparable key"
    for key in compared:
        assert py[key] == cli[key], key


def test_batch_equals_cli(graph, cli_json):
    cli = cli_json("optimize", "--json", graph)
    py = omnimapper.optimize(graph)
    assert_same_report(py, cli)
    assert py["final_chi2"] < py["initial_chi2"]
    assert py["vertices"] == len(py["estimates"]) == 100


@pytest.mark.parametrize("flags,kwargs", [
    (["--mode", "incremental", "--window", "5", "--robust", "huber:1.0"],
     dict(mode="incremental", window=5, robust="huber:1.0")),
    (["--init", "chordal", "--solver", "dogleg", "--max-iterations", "3"],
     dict(init="chordal", solver="dogleg", max_iterations=3)),
])
def test_options_equal_cli_flags(graph, cli_json, flags, kwargs):
    cli = cli_json("optimize", "--json", *flags, graph)
    py = omnimapper.optimize(graph, **kwargs)
    assert_same_report(py, cli)


def test_graph_object_and_output(graph, tmp_path):
    g = omnimapper.read_graph(graph)
    assert (g.dimension, g.vertices, g.edges) == (2, 100, 314)
    out = tmp_path / "optimised.g2o"
    from_object = omnimapper.optimize(g, output=out)
    from_file = omnimapper.optimize(graph)
    assert from_object["final_chi2"] == from_file["final_chi2"]
    assert from_object["input"] == ""
    assert from_object["output"] == str(out)
    # The written graph's vertices are the returned estimates (17 digits).
    written = omnimapper.read_graph(out).initial
    assert written.keys() == from_object["estimates"].keys()
    for vid, pose in from_object["estimates"].items():
        np.testing.assert_allclose(written[vid], pose, rtol=0, atol=1e-12)


def test_edge_information_as_written(tmp_path):
    path = tmp_path / "two.g2o"
    path.write_text("VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 0 0\nFIX 0\n"
                    "EDGE_SE2 0 1 1 0 0 10 1 2 20 3 30\n")
    g = omnimapper.read_graph(path)
    assert g.fixed == {0}
    (edge,) = g.edge_list
    assert (edge["from"], edge["to"]) == (0, 1)
    np.testing.assert_array_equal(edge["information"], [[10, 1, 2], [1, 20, 3], [2, 3, 30]])


def test_errors_name_the_problem(graph, tmp_path):
    with pytest.raises(omnimapper.Error, match="missing.g2o"):
        omnimapper.optimize(tmp_path / "missing.g2o")
    with pytest.raises(omnimapper.Error, match="bogus"):
        omnimapper.optimize(graph, mode="bogus")
    bad = tmp_path / "bad.g2o"
    bad.write_text("VERTEX_SE2 0 0 0 0\nEDGE_SE2 0 1 1 0 zero 1 0 0 1 0 1\n")
    with pytest.raises(omnimapper.Error, match="bad.g2o:2"):
        omnimapper.read_graph(bad)
