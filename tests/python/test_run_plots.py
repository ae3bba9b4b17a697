"""The eps_1(t) figure of a double-cell run (python/granseg_plot.py plot_eps1) for each verdict:
segregated (eps drawn), not resolved (eps null: the raw mean drawn, said so) and no
segregation analysis at all. Needs only matplotlib:

    python3 -m pytest -q tests/python/test_run_plots.py
"""
import importlib.util
import os

import pytest

_spec = importlib.util.spec_from_file_location(
    "granseg_plot", os.path.join(os.path.dirname(__file__), "..", "..", "python", "granseg_plot.py"))
gp = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(gp)

T = [0.1 * k for k in range(200)]
SERIES = {"t": T, "eps_1": [0.2 * min(1.0, t / 10.0) for t in T]}
CONFIG = {"particles": {"count": 2400}, "drive": {"frequency": 7.0, "amplitude": 2e-3}, "run": {"duration": 20.0, "seed": 1},
          "cell": {"kind": "double"}}


@pytest.mark.parametrize("segregation", [
    {"verdict": "segregated", "segregated": True, "eps": 0.2, "eps_raw": 0.2, "tau": 9.0, "steady_start": 15.0},
    {"verdict": "not resolved", "segregated": False, "eps": None, "eps_raw": 0.2, "tau": None, "steady_start": 15.0},
    None,
])
def test_eps1_figure_is_written_for_every_verdict(tmp_path, segregation):
    summary = {"segregation": segregation} if segregation else {}
    path = gp.plot_eps1(str(tmp_path), summary, SERIES, CONFIG)
    assert path and os.path.getsize(os.path.join(tmp_path, "eps1.png")) > 0
