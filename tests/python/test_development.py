"""python/granseg_development.py on synthetic results.csv files: the Wilson interval against its
closed form, the median of censored development times, and a run too short for the fraction.

    python3 -m pytest -q tests/python/test_development.py
"""
import csv
import importlib.util
import os

import pytest

_spec = importlib.util.spec_from_file_location(
    "granseg_development", os.path.join(os.path.dirname(__file__), "..", "..", "python", "granseg_development.py"))
gd = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(gd)


def test_wilson_interval_of_half():
    # k = 4 of n = 8 at z = 1: centre (1/2 + 1/16) / (9/8) = 1/2, half-width sqrt(1/32 + 1/256) / (9/8) = 1/6
    lo, hi = gd.wilson(4, 8)
    assert lo == pytest.approx(1 / 3, abs=1e-12) and hi == pytest.approx(2 / 3, abs=1e-12)


def test_wilson_interval_of_none_starts_at_zero():
    # k = 0: centre = half-width = (z^2 / 2n) / (1 + z^2 / n) = (1/16) / (9/8) = 1/18
    lo, hi = gd.wilson(0, 8)
    assert lo == 0.0 and hi == pytest.approx(1 / 9, abs=1e-12)


def test_median_of_five_reached_among_eight_and_a_bound_below_half():
    ends = [300.0] * 8
    five = [100.0, 150.0, 200.0, 250.0, 120.0, None, None, None]
    s = gd.summarize(five, ends, 176.0)
    assert s["reached"] == 5 and s["median"] == pytest.approx(225.0)  # sorted 100 120 150 200 250 > > >: (200 + 250) / 2
    assert s["by_count"] == 3  # 100, 120, 150 by 176 s
    three = [100.0, None, None, None, 120.0, None, None, 90.0]
    s = gd.summarize(three, ends, 176.0)
    assert "median" not in s and s["median_bound"] == pytest.approx(297.5)


def test_runs_shorter_than_the_time_give_no_fraction(tmp_path, capsys):
    header = ["point", "seed", "simulated_time", "time_to_eps_0.1", "time_to_eps_0.2", "time_to_eps_0.3"]
    with open(tmp_path / "results.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerow(["p000", 1, 150, 40, 90, ""])
        w.writerow(["p000", 2, 150, 60, "", ""])
    assert gd.main([str(tmp_path), "--by", "176", "--csv", str(tmp_path / "out.csv")]) == 0
    text = capsys.readouterr().out
    assert "| 0.1 | 2/2 | 40, 60 | runs end before it | 50 |" in text
    assert "| 0.3 | 0/2 | >148, >148 | runs end before it | >148 |" in text
    with open(tmp_path / "out.csv") as f:
        rows = list(csv.DictReader(f))
    assert [r["level"] for r in rows] == ["0.1", "0.2", "0.3"] and rows[1]["median_lower_bound"] == "147.5"
