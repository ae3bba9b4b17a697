"""granseg from Python: set up, run, observe and analyse a simulation in one process.

    import granseg
    cfg = granseg.Config.from_file("scenarios/single_cell.toml")
    cfg["drive.frequency"] = 20          # validated as the CLI validates --set
    run = granseg.run(cfg, out="out/f20")  # the same directory the CLI writes
    run.profile["fraction"], run.summary["virtual_windows"]

The compiled core (_granseg) runs the same library code as the command line: a run here is
bitwise the CLI's run of the same config.
"""
import csv
import io
import json
import os
import shutil
import tempfile

import numpy as np

from ._granseg import Config, ConfigError, ContainmentError, System, build_version, segregation, _flux_model, _run_into

__all__ = ["Config", "ConfigError", "ContainmentError", "System", "Run", "run", "load", "flux_model",
           "segregation", "build_version"]
__version__ = build_version()

# A config error carries the key and what is wrong with the value, as the CLI prints them.
ConfigError.key = property(lambda self: self.args[1] if len(self.args) > 1 else "")
ConfigError.message = property(lambda self: self.args[2] if len(self.args) > 2 else str(self))
ConfigError.__str__ = lambda self: str(self.args[0]) if self.args else ""


def _read_csv(text):
    """A CSV table as a dict of numpy arrays (floats where every value is a number)."""
    rows = list(csv.reader(io.StringIO(text)))
    if not rows:
        return {}
    header, body = rows[0], rows[1:]
    table = {}
    for k, name in enumerate(header):
        column = [r[k] for r in body]
        try:
            table[name] = np.array([float(v) if v != "" else np.nan for v in column])
        except ValueError:
            table[name] = np.array(column)
    return table


def _frame(table):
    """A pandas DataFrame where pandas is installed, else the dict itself."""
    try:
        import pandas
    except ImportError:
        return table
    return pandas.DataFrame(table)


_RUN_FILES = ("summary.json", "config.toml", "timeseries.csv", "profile.csv", "final_state.csv")


class Run:
    """A finished run: the outputs of its directory (`dir`), or, for a run made without one,
    their contents kept in memory (`dir` is None)."""

    def __init__(self, directory=None, contents=None):
        self.dir = os.fspath(directory) if directory is not None else None
        self._contents = contents

    def _text(self, name):
        if self._contents is not None:
            if name not in self._contents:
                raise FileNotFoundError(f"this run wrote no {name}")
            return self._contents[name]
        path = os.path.join(self.dir, name)
        if not os.path.exists(path):
            raise FileNotFoundError(f"{self.dir} has no {name} (a run restored from the archive keeps only "
                                    "config.toml, summary.json, a thinned timeseries.csv and profile.csv)")
        with open(path) as f:
            return f.read()

    @property
    def summary(self):
        return json.loads(self._text("summary.json"))

    @property
    def config(self):
        """The fully resolved config that produced the run."""
        if self.dir is not None:
            return Config.from_file(os.path.join(self.dir, "config.toml"))
        with tempfile.NamedTemporaryFile("w", suffix=".toml") as f:
            f.write(self._text("config.toml"))
            f.flush()
            return Config.from_file(f.name)

    @property
    def timeseries(self):
        return _frame(_read_csv(self._text("timeseries.csv")))

    @property
    def profile(self):
        return _frame(_read_csv(self._text("profile.csv")))

    @property
    def final_state(self):
        """x, y, z, vx, vy, vz, wx, wy, wz per particle (by id), as an (N, 9) array."""
        return np.loadtxt(io.StringIO(self._text("final_state.csv")), delimiter=",", skiprows=1, ndmin=2)

    @property
    def segregation(self):
        """The double cell's segregation analysis (eps, tau, verdict, ...), or None."""
        return self.summary.get("segregation")


def run(cfg, out=None, progress=True):
    """Run `cfg` (a Config or a dict) in this process and return its Run.

    With `out`, the run writes exactly the directory `granseg run CONFIG --out OUT` writes and
    Ctrl-C stops it with a checkpoint there (KeyboardInterrupt; resume with
    `granseg run --resume OUT`). Without, it runs in a temporary directory whose outputs are
    read into memory before it is removed."""
    if not isinstance(cfg, Config):
        cfg = Config(cfg)
    if out is not None:
        _run_into(cfg, os.fspath(out), progress)
        return Run(out)
    scratch = tempfile.mkdtemp(prefix="granseg_")
    try:
        _run_into(cfg, scratch, progress)
        contents = {}
        for name in _RUN_FILES:
            path = os.path.join(scratch, name)
            if os.path.exists(path):
                with open(path) as f:
                    contents[name] = f.read()
        return Run(contents=contents)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def _is_run_directory(d):
    """A run's directory: its config.toml and a summary.json of a run (steps taken). A run
    restored from the archive (python/granseg_archive.py) has no final_state.csv and a thinned
    timeseries.csv, and is a run all the same."""
    summary, config = os.path.join(d, "summary.json"), os.path.join(d, "config.toml")
    if not (os.path.exists(summary) and os.path.exists(config)):
        return False
    with open(summary) as f:
        try:
            return "steps" in json.load(f)
        except json.JSONDecodeError:
            return False


def load(directory):
    """Read a granseg output directory: a run (Run), or a flux scan, sweep or model directory
    (a dict of its tables and summary)."""
    d = os.fspath(directory)
    if _is_run_directory(d):
        return Run(d)
    out = {}
    for name in ("flux.csv", "results.csv", "points.csv", "timeseries.csv", "bifurcation.csv"):
        path = os.path.join(d, name)
        if os.path.exists(path):
            with open(path) as f:
                out[name[:-4]] = _frame(_read_csv(f.read()))
    for name in ("summary.json", "points.json", "comparison.json"):
        path = os.path.join(d, name)
        if os.path.exists(path):
            with open(path) as f:
                out[name[:-5]] = json.load(f)
    if not out:
        raise FileNotFoundError(f"{d}: not a granseg run, flux, sweep or model directory")
    return out


def flux_model(table, total, window=None, duration=300.0, n1=None, smooth="makima", sample_interval=0.05):
    """The flux model (paper Eq. 10) for `total` particles, as `granseg model` solves it.

    `table`: a flux.csv path or directory (then `window` names the window when it has several),
    or a dict with arrays "N", "rate" and optionally "rate_stderr". Returns a dict: t, N_1,
    eps_1 (numpy arrays), critical_total_N, fixed_points (N_1, eps, stability) and segregation
    (eps, tau, verdict by the DEM's definitions)."""
    if isinstance(table, (str, os.PathLike)):
        path = os.fspath(table)
        if os.path.isdir(path):
            path = os.path.join(path, "flux.csv")
        with open(path) as f:
            t = _read_csv(f.read())
        windows = sorted(set(t["window"]))
        if window is None:
            if len(windows) != 1:
                raise ValueError(f"{path} holds the windows {windows}: say which with window=")
            window = windows[0]
        rows = t["window"] == window
        if not rows.any():
            raise ValueError(f"{path} has no window {window!r} (it has {windows})")
        table = {"N": t["N"][rows], "rate": t["rate"][rows], "rate_stderr": t["rate_stderr"][rows]}
    n = [int(v) for v in np.asarray(table["N"])]
    rate = [float(v) for v in np.asarray(table["rate"])]
    err = [float(v) for v in np.asarray(table.get("rate_stderr", []))]
    return _flux_model(n, rate, err, float(total), float(duration), n1, smooth, float(sample_interval))
