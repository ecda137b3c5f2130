"""OmniMapper from Python: mapping runs, pose-graph optimisation, trajectory
evaluation and dataset readers of the C++ library, with measurement plugins
written in Python.

    import omnimapper
    summary = omnimapper.run("configs/odometry_gps_2d.yaml", output="out")
    summary.trajectory          # N x 8 NumPy array: t, x, y, z, qx, qy, qz, qw
    omnimapper.eval.ape("gt.tum", summary.trajectory)["rmse"]

Reference: docs/python.md. Units are SI (seconds, metres, radians); a plain
number used as a stamp is seconds, omnimapper.Timestamp is exact
nanoseconds. Library errors raise omnimapper.Error with the library's message.
"""

from ._core import (  # noqa: F401  (re-exported)
    Element,
    Error,
    Key,
    MapperContext,
    PoseGraph,
    Reader,
    RunSummary,
    Timestamp,
    optimize,
    plugin_types,
    read,
    read_graph,
)
from ._core import _run
from . import eval  # noqa: F401  (omnimapper.eval.ape / rpe / evaluate)

__all__ = [
    "Element", "Error", "Key", "MapperContext", "PoseGraph", "Reader", "RunError", "RunSummary",
    "Timestamp", "eval", "optimize", "plugin_types", "read", "read_graph", "register_plugin",
    "run", "unregister_plugin",
]

# Python measurement plugins by type name (register_plugin), added to the
# stock registry of every run().
_registered_plugins = {}


class RunError(Error):
    """A run that a runtime error stopped (a plugin rejected an element under
    run.element_errors: fail, or the reader failed). The outputs were still
    written; ``summary`` is the RunSummary and ``str(error)`` its status."""

    def __init__(self, summary):
        super().__init__(summary.status)
        self.summary = summary


def register_plugin(type_name, factory):
    """Makes ``factory`` the measurement plugin type ``type_name`` in every
    later run(); a config entry ``{type: type_name, sensors: [...]}`` then
    creates it.

    ``factory(name, params)`` is called once per config entry with the
    instance name and the entry's ``params`` dict (``sensors`` is taken from
    the entry) and returns the plugin: an object with ``process(element,
    ctx)`` and optionally ``start(ctx)``, ``flush()``, ``stop()`` and
    ``needs_raw_data`` (default True). A class whose ``__init__(self, name,
    params)`` matches is a factory. ``ctx`` is an omnimapper.MapperContext.
    """
    if not callable(factory):
        raise TypeError("register_plugin: factory must be callable(name, params)")
    if not isinstance(type_name, str) or not type_name:
        raise TypeError("register_plugin: type_name must be a non-empty string")
    _registered_plugins[type_name] = factory


def unregister_plugin(type_name):
    """Removes a type added by register_plugin (KeyError when unknown)."""
    del _registered_plugins[type_name]


def run(config=None, *, yaml=None, base_dir=None, dataset=None, output=None, rate=None,
        fast=False, start=None, end=None, log_level="", plugins=None, progress=None,
        check=True):
    """Runs the mapping job a config describes, as ``omnimapper run`` does,
    and returns its RunSummary.

    config: path of a YAML config (docs/config.md), or yaml: its text (then
    relative dataset paths resolve against base_dir). dataset, output, rate,
    fast, start, end and log_level are the ``run`` command's overrides
    (--dataset, --output, --rate, --fast, --start, --end; log_level replaces
    logging.level). plugins: {type name: factory} added to the registered
    Python plugins for this run only. progress: called with a dict
    (elements, t, fraction, poses, wall_time_s, done) about five times a
    second. check: raise RunError when a runtime error stopped the run
    (False: return the summary; see summary.ok / summary.status).

    The run holds no GIL except inside the Python callbacks; Ctrl-C stops
    it (outputs are still written) and raises KeyboardInterrupt.
    """
    types = dict(_registered_plugins)
    types.update(plugins or {})
    summary = _run(config, yaml=yaml, base_dir=base_dir, dataset=dataset, output=output,
                   rate=rate, fast=fast, start=start, end=end, log_level=log_level,
                   plugins=types, progress=progress)
    if check and not summary.ok:
        raise RunError(summary)
    return summary
