"""python/granseg_flux_compare.py on synthetic flux tables: a table against itself, a table
shifted by 3 standard errors at every count, and the mean ratio's error for one count, each
against its closed form.

    python3 -m pytest -q tests/python/test_flux_compare.py
"""
import importlib.util
import math
import os

import pytest

_spec = importlib.util.spec_from_file_location(
    "granseg_flux_compare", os.path.join(os.path.dirname(__file__), "..", "..", "python", "granseg_flux_compare.py"))
fc = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(fc)


def table(rates):
    return {n: (f, se) for n, f, se in rates}


def test_a_table_against_itself_is_not_distinguishable():
    t = table([(100, 10.0, 1.0), (200, 20.0, 1.5), (300, 25.0, 2.0)])
    c = fc.compare(t, t)
    assert c["chi2"] == 0.0 and c["p"] == pytest.approx(1.0) and c["ratio"] == pytest.approx(1.0)
    assert c["verdict"] == "not distinguishable"


def test_three_combined_errors_at_four_counts_differ():
    base = table([(n, 40.0, 1.0) for n in (100, 200, 300, 400)])
    # se_other = se_base = 1: combined sqrt(2); a shift of 3 sqrt(2) is z = 3 at each count
    other = table([(n, 40.0 + 3.0 * math.sqrt(2.0), 1.0) for n in (100, 200, 300, 400)])
    c = fc.compare(base, other)
    assert c["chi2"] == pytest.approx(36.0) and c["counts"] == 4 and c["beyond_2sigma"] == 4
    assert c["p"] < 1e-6 and c["verdict"] == "differ"  # chi^2(4) survival at 36: 2.9e-7


def test_mean_ratio_error_of_one_count():
    c = fc.compare(table([(500, 10.0, 1.0)]), table([(500, 12.0, 1.0)]))
    assert c["ratio"] == pytest.approx(1.2)
    assert c["ratio_se"] == pytest.approx(1.2 * math.sqrt((1 / 12) ** 2 + (1 / 10) ** 2))


def test_only_common_counts_are_compared():
    c = fc.compare(table([(100, 10.0, 1.0), (200, 20.0, 1.0)]), table([(200, 20.0, 1.0), (300, 5.0, 1.0)]))
    assert c["counts"] == 1 and c["chi2"] == 0.0
    assert fc.compare(table([(100, 1.0, 1.0)]), table([(300, 1.0, 1.0)])) is None


def test_a_scaled_table_matches_the_base_it_was_scaled_from(tmp_path, capsys):
    # F at twice the drive frequency, twice the rates: scaled by 1/2 it is the base again.
    base, fast = tmp_path / "base.csv", tmp_path / "fast.csv"
    base.write_text("N,window,rate,rate_stderr\n100,x20mm,10,1\n200,x20mm,20,1\n")
    fast.write_text("N,window,rate,rate_stderr\n100,x20mm,20,2\n200,x20mm,40,2\n")
    assert fc.main([str(base), str(fast), "--scale", "0.5"]) == 0
    row = capsys.readouterr().out.strip().splitlines()[-1]
    assert "x 0.5 | 2 | 1.000 ± " in row and "0.0 / 2" in row and row.endswith("not distinguishable |")
    assert fc.main([str(base), str(fast), "--scale", "0.5", "2"]) == 2
