"""The report's verdict rules (python/granseg_report.py) on small synthetic numbers and tables:
for every rule at least one case that agrees, one that differs and one that is not resolved,
each following from the rule's stated tolerance (2 standard errors inside/outside a range, 3
combined standard errors for a difference). Run by scripts/test.sh:

    python3 -m pytest -q tests/python
"""
import csv
import json
import math
import os
import statistics
import sys
import types

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "python"))
import granseg_report as gr  # noqa: E402

A, D, U = gr.AGREES, gr.DIFFERS, gr.UNRESOLVED


def test_interval():
    assert gr.rule_interval(0.40, 0.02, 0.30, 0.50)[0] == A   # 0.36-0.44 inside
    assert gr.rule_interval(0.20, 0.02, 0.30, 0.50)[0] == D   # 0.16-0.24 below
    assert gr.rule_interval(0.31, 0.02, 0.30, 0.50)[0] == U   # 0.27-0.35 straddles 0.30
    assert gr.rule_interval(0.40, None, 0.30, 0.50)[0] == U   # no error, no verdict
    assert "inside [0.3, 0.5]" in gr.rule_interval(0.4, 0.01, 0.3, 0.5)[1]


def test_near_uniform():
    assert gr.rule_near_uniform(0.052, 0.001, 0.050, 0.001)[0] == A   # ratio 1.04 ± 0.03
    # The committed quick report's N = 500 profile: the first slab holds 3.9 times the 19th.
    assert gr.rule_near_uniform(0.0893, 0.0038, 0.0227, 0.001)[0] == D
    assert gr.rule_near_uniform(0.070, 0.004, 0.050, 0.004)[0] == U   # 1.4 ± 0.14 straddles 1.5
    # An empty last slab: no crash; unbounded ratio.
    assert gr.rule_near_uniform(0.3, 0.01, 0.0, 0.0)[0] == D
    assert gr.rule_near_uniform(0.0, 0.0, 0.0, 0.0)[0] == U


def test_exceeds():
    assert gr.rule_exceeds(10.0, 1.0, 5.0, 1.0)[0] == A   # 5 > 3 x 1.41
    assert gr.rule_exceeds(5.0, 1.0, 10.0, 1.0)[0] == D
    assert gr.rule_exceeds(7.0, 1.0, 5.0, 1.0)[0] == U    # 2 < 4.2
    assert gr.rule_exceeds(7.0, None, 5.0, 1.0)[0] == U


def test_non_monotonic():
    peaked = [(200, 30, 1), (400, 50, 1), (600, 40, 1), (800, 30, 1)]
    rising = [(200, 30, 1), (400, 40, 1), (600, 45, 1), (800, 50, 1)]
    flat = [(200, 30, 2), (400, 50, 2), (600, 48, 2), (800, 46, 2)]  # falls by 4 < 3 x 2.8
    assert gr.rule_non_monotonic(peaked)[0] == A
    assert gr.rule_non_monotonic(rising)[0] == D
    assert gr.rule_non_monotonic(flat)[0] == U
    assert gr.rule_non_monotonic(peaked[:2])[0] == U


def test_independent():
    assert gr.rule_independent([(0.40, 0.01), (0.42, 0.01), (0.41, 0.01)])[0] == A   # 0.02 <= 0.042
    assert gr.rule_independent([(0.40, 0.01), (0.30, 0.01)])[0] == D                 # 0.10 > 0.042
    assert gr.rule_independent([(0.40, 0.01)])[0] == U
    assert gr.rule_independent([(0.40, 0.01), (0.30, None)])[0] == U


def test_grows():
    assert gr.rule_grows([(1200, 0.1, 0.01), (1500, 0.2, 0.01), (2000, 0.35, 0.01)])[0] == A
    assert gr.rule_grows([(1200, 0.3, 0.01), (1500, 0.2, 0.01), (2000, 0.35, 0.01)])[0] == D  # a fall of 10 s.e.
    assert gr.rule_grows([(1200, 0.30, 0.02), (1500, 0.32, 0.02)])[0] == U
    assert gr.rule_grows([(1200, 0.30, 0.02)])[0] == U


def test_onset():
    assert gr.rule_onset([900, 1000], [1200, 1500], 900, 1300)[0] == A
    assert gr.rule_onset([], [500, 900], 900, 1300)[0] == D          # segregated below the range
    assert gr.rule_onset([900, 1100, 1300, 1500], [], 900, 1300)[0] == D  # quiet beyond it, none segregated
    assert gr.rule_onset([700], [1500], 900, 1300)[0] == U          # bracket wider than the range
    assert gr.rule_onset([900], [], 900, 1300)[0] == U


def test_zero_nonzero_zero():
    ns, s = "not segregated", "segregated"
    assert gr.rule_zero_nonzero_zero([ns, s, s, ns])[0] == A
    assert gr.rule_zero_nonzero_zero([s, s, ns])[0] == D
    assert gr.rule_zero_nonzero_zero([ns, U, ns])[0] == U
    assert gr.rule_zero_nonzero_zero([ns, s])[0] == U


def test_evidence_refuses_single_seed_still_changing_and_unresolved_runs():
    assert gr.Evidence(runs=3, segregated=3).unresolved_because() == ""
    assert gr.Evidence(runs=3, segregated=3).flag() == "segregated"
    assert "single seed" in gr.Evidence(runs=1, segregated=1).unresolved_because()
    assert gr.Evidence(runs=1, segregated=1).flag() == U
    assert "still changing" in gr.Evidence(runs=3, segregated=3, still_changing=1, duration=100).unresolved_because()
    why = gr.Evidence(runs=3, not_segregated=2, not_resolved=1, reason="run about 400 s").unresolved_because()
    assert "400 s" in why
    assert gr.Evidence(runs=2, segregated=1, not_segregated=1).flag() == U  # seeds disagree
    assert gr.combine([A, A]) == A and gr.combine([A, U]) == U and gr.combine([U, D]) == D


# -------------------------------------------------------------------------------------------
# A synthetic reproduction directory: the Fig. 4 study with one count, so the rows follow from
# the numbers written here.

def write_csv(path, rows):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)


def fig4_dir(tmp_path, fraction, fraction_stderr, count=500):
    root = tmp_path / "reproduce"
    st = root / "fig4_density_profiles"
    run = st / "runs" / "p000" / "s1"
    run.mkdir(parents=True)
    (root / "reproduce.json").write_text(json.dumps({"mode": "quick", "build": "test", "studies": [
        {"name": "fig4_density_profiles", "points": 1, "seeds": 1, "runs": 1}]}))
    (st / "points.json").write_text(json.dumps([{"point": "p000", "values": {"particles.count": str(count)}}]))
    write_csv(st / "results.csv", [{"point": "p000", "particles.count": count, "seed": 1}])
    write_csv(st / "points.csv", [{"point": "p000", "particles.count": count, "runs": 1}])
    (run / "summary.json").write_text(json.dumps({"N": count, "simulated_time": 10.0, "profile": {
        "fraction": fraction, "fraction_stderr": fraction_stderr, "slab_width": 0.004, "slabs": len(fraction)}}))
    return str(root)


@pytest.mark.parametrize("fraction, verdict", [
    ([0.05] * 20, A),                                  # uniform
    ([0.2] + [0.8 / 19] * 18 + [0.0], D),              # an empty piston slab
    ([0.5, 0.3, 0.2] + [0.0] * 17, D),                 # empty slabs everywhere beyond the cluster
])
def test_fig4_rows_from_a_synthetic_table(tmp_path, fraction, verdict):
    root = fig4_dir(tmp_path, fraction, [0.002] * len(fraction))
    r = gr.Report(root)
    r.fig4()
    first = r.rows[0]
    assert first[0] == "Fig. 4" and first[4] == verdict
    assert "first/last slab ratio" in first[3]  # the row states its rule
    r.write()
    assert os.path.exists(os.path.join(root, "report.md"))


def _run(eps_raw, t_dev, verdict="not resolved"):
    dev = [{"level": 0.1, "time": 1.0}] + ([{"level": 0.2, "time": t_dev}] if t_dev is not None else [])
    return {"segregation": {"eps_raw": eps_raw, "verdict": verdict, "development": dev}}


def test_sensitivity_shifts():
    # Seed means and their standard errors by hand: [0.30, 0.31, 0.32] -> 0.31 +- 0.00577; a
    # shift of 0.05 against 3 x 0.00816 = 0.0245 is one, of 0.01 is none.
    base = gr.sensitivity_variant([_run(0.30, 100.0, "segregated"), _run(0.31, 110.0), _run(0.32, 120.0)])
    assert base["runs"] == 3 and base["segregated"] == 1
    assert base["eps_raw"][0] == pytest.approx(0.31) and base["eps_raw"][1] == pytest.approx(0.01 / 3 ** 0.5)
    moved = gr.sensitivity_variant([_run(0.35, 200.0), _run(0.36, 210.0), _run(0.37, 220.0)])
    same = gr.sensitivity_variant([_run(0.31, 105.0), _run(0.32, 115.0), _run(0.33, None)])
    assert same["t_dev"][2] == 2  # a run that never reaches the level has no time, and is left out
    shifts = {name: (d, e, sig) for name, d, e, sig in gr.sensitivity_shifts(base, moved)}
    assert shifts["eps_raw"][0] == pytest.approx(0.05) and shifts["eps_raw"][2] is True
    assert shifts["time to the level"][0] == pytest.approx(100.0) and shifts["time to the level"][2] is True
    shifts = {name: (d, e, sig) for name, d, e, sig in gr.sensitivity_shifts(base, same)}
    assert shifts["eps_raw"][2] is False
    assert shifts["time to the level"][0] == pytest.approx(0.0) and shifts["time to the level"][2] is False
    lone = gr.sensitivity_variant([_run(0.4, 90.0)])  # one seed: no scatter, no error, no call
    assert gr.sensitivity_shifts(base, lone)[0][3] is None


def test_onset_transition():
    # Quiet 800-1100, 1150 and 1200 undecided, segregated from 1250: the bracket is (1100, 1250)
    # and only 1150 and 1200 lie strictly inside it.
    flags = [(800, "not segregated"), (1000, "not segregated"), (1100, "not segregated"), (1150, U), (1200, U),
             (1250, "segregated"), (1300, "segregated")]
    b = gr.onset_bracket(flags)
    assert b == (1100, 1250)
    assert gr.in_transition(1150, b) and gr.in_transition(1200, b)
    assert not gr.in_transition(1000, b) and not gr.in_transition(1100, b) and not gr.in_transition(1300, b)
    # A bracket needs both ends: with no quiet N, or no segregated N, nothing is inside it.
    assert not gr.in_transition(900, gr.onset_bracket([(900, U), (1000, "segregated")]))
    assert not gr.in_transition(900, gr.onset_bracket([(900, U), (1000, "not segregated")]))
    # A quiet N above the first segregated one does not move the bracket's top.
    assert gr.onset_bracket([(1000, "segregated"), (1100, "not segregated"), (900, "not segregated")]) == (900, 1000)


def test_every_row_maps_to_its_studies():
    # Each figure label the report emits (its claims and results) must name the studies it
    # reads, or an interim row would carry no mark: read them from the report's source.
    import re
    with open(gr.__file__) as f:
        source = f.read()
    labels = set(re.findall(r'\("((?:Fig\. [0-9a-z-]+(?: \([a-z]+\))?)|Sensitivity)", ', source))
    assert {"Fig. 4", "Fig. 6a", "Fig. 6b", "Fig. 7-8", "Fig. 9", "Fig. 10", "Fig. 10b", "Fig. 11", "Fig. 12",
            "Fig. 10b (near)", "Fig. 12 (near)"} <= labels
    assert labels <= set(gr.FIGURE_STUDIES), labels - set(gr.FIGURE_STUDIES)


def test_interim_mark():
    done = {"fig9_eps_vs_N": (28, 30), "fig6_flux_function": (51, 51), "fig10_eps": (15, 15), "fig10b_g": (3, 15)}
    assert gr.interim_mark("Fig. 9", done) == "interim: fig9_eps_vs_N 28 of 30 runs"
    assert gr.interim_mark("Fig. 6b", done, "runs missing") == "runs missing: fig9_eps_vs_N 28 of 30 runs"
    assert gr.interim_mark("Fig. 6a", done) == ""
    assert gr.interim_mark("Fig. 10", done) == ""  # fig10_ does not read fig10b
    assert gr.interim_mark("Fig. 10b", done) == "interim: fig10b_g 3 of 15 runs"


def test_needs_near():
    assert gr.rule_needs_near(["segregated", "segregated", "not segregated"])[0] == A
    assert gr.rule_needs_near(["not segregated", "not segregated", "not segregated"])[0] == D  # never segregates
    assert gr.rule_needs_near(["segregated", "segregated"])[0] == D  # also far from the piston
    assert gr.rule_needs_near(["segregated", U, "not segregated"])[0] == U
    assert gr.rule_needs_near(["segregated"])[0] == U


def test_seeds_to_place():
    # tau 322 +- 64 at 3 seeds: the error 64 sqrt(3) / sqrt(n); 22 s from the bound 300 needs
    # 2 x 110.9 / sqrt(n) < 22, n > (2 x 110.9 / 22)^2 = 101.6: 102 seeds.
    assert gr.seeds_to_place(322.0, 64.0, 3, (100, 300)) == 102
    assert gr.seeds_to_place(300.0, 64.0, 3, (100, 300)) is None   # on the bound: no number of seeds
    assert gr.seeds_to_place(322.0, None, 3, (100, 300)) is None
    assert gr.seeds_to_place(350.0, 30.0, 3, (100, 300)) == 5       # (2 x 30 sqrt(3) / 50)^2 = 4.3


def test_power_law_fit():
    # Points exactly on 1/tau = 0.01 Gamma^0.8 with 10 % errors: the slope comes back, and its
    # error is 1 / sqrt(sum w (x - mean x)^2) with w = 1 / 0.1^2 = 100 and x = ln(0.5), 0, ln(2)
    # (mean 0): 1 / sqrt(200 ln(2)^2) = 0.1020; no scatter beyond the errors, so no scaling.
    pts = [(g, 100.0 * g ** -0.8, 10.0 * g ** -0.8) for g in (0.5, 1.0, 2.0)]
    slope, slope_se, predict = gr.power_law_fit(pts)
    assert slope == pytest.approx(0.8, abs=1e-12)
    assert slope_se == pytest.approx(1.0 / math.sqrt(200.0 * math.log(2.0) ** 2), rel=1e-12)
    rate, rate_se = predict(4.0)
    assert rate == pytest.approx(0.01 * 4.0 ** 0.8, rel=1e-12)
    # ln(rate)'s variance at x = ln 4: 1/sum w + x^2 / Sxx = 1/300 + ln(4)^2 / (200 ln(2)^2) = 1/300 + 0.02
    assert rate_se == pytest.approx(rate * math.sqrt(1.0 / 300 + 0.02), rel=1e-12)
    assert gr.power_law_fit(pts[:2]) is None                      # two points: no error for the slope
    assert gr.power_law_fit(pts[:2] + [(2.0, 57.0, None)]) is None  # a missing error


def test_power_law_fit_scales_errors_by_the_scatter():
    # Equal 1 % errors but points off any line: the slope's error grows by sqrt(chi^2 / (n - 2)).
    pts = [(0.5, 200.0, 2.0), (1.0, 80.0, 0.8), (2.0, 50.0, 0.5)]
    slope, slope_se, _ = gr.power_law_fit(pts)
    x = [math.log(0.5), 0.0, math.log(2.0)]
    y = [-math.log(t) for _, t, _ in pts]
    b = sum(xi * yi for xi, yi in zip(x, y)) / sum(xi * xi for xi in x)   # mean x = 0
    chi2 = sum(((yi - sum(y) / 3 - b * xi) / 0.01) ** 2 for xi, yi in zip(x, y))
    assert slope == pytest.approx(b, rel=1e-12)
    assert slope_se == pytest.approx(math.sqrt(chi2 / 1.0) / math.sqrt(sum((xi / 0.01) ** 2 for xi in x)), rel=1e-9)


def test_rate_linear_then_saturating():
    def taus(exponent, err, gammas=(0.5, 1.0, 2.0)):
        return [(g, 100.0 * g ** -exponent, err * 100.0 * g ** -exponent) for g in gammas]
    # Linear at low Gamma (slope 1 +- 0.03), and at Gamma = 10 1/tau = 1/30 where the line says 1/10.
    v, _, parts = gr.rule_rate_linear_then_saturating(taus(1.0, 0.03) + [(10.0, 30.0, 1.0)])
    assert (v, parts["linear"], parts["saturates"]) == (A, A, A)
    assert parts["slope"] == pytest.approx(1.0)
    # The zero-g scaling, 1/tau as Gamma^0.5 throughout: the slope 0.5 +- 0.03 is not about 1, and
    # Gamma = 10 keeps to the line (the saturation part cannot tell).
    v, _, parts = gr.rule_rate_linear_then_saturating(taus(0.5, 0.03, (0.5, 1.0, 2.0, 5.0, 10.0)))
    assert (v, parts["linear"], parts["saturates"]) == (D, D, U)
    # Linear all the way: the low-Gamma part agrees, the saturation is not resolved.
    v, _, parts = gr.rule_rate_linear_then_saturating(taus(1.0, 0.03, (0.5, 1.0, 2.0, 10.0)))
    assert (v, parts["linear"], parts["saturates"]) == (U, A, U)
    # Faster than the line at the top: 1/tau = 1/2 at Gamma = 10 where the line says 1/10.
    v, _, parts = gr.rule_rate_linear_then_saturating(taus(1.0, 0.03) + [(10.0, 2.0, 0.1)])
    assert (v, parts["saturates"]) == (D, D)
    # 40 % errors: the slope 1 +- 0.4 straddles the range.
    v, _, parts = gr.rule_rate_linear_then_saturating(taus(1.0, 0.4))
    assert (v, parts["linear"]) == (U, U)
    assert "top" not in parts   # no Gamma at or above LOW_GAMMA
    # Fewer than three low-Gamma points: no slope.
    v, _, parts = gr.rule_rate_linear_then_saturating(taus(1.0, 0.03, (0.5, 1.0)) + [(10.0, 30.0, 1.0)])
    assert v == U and parts["slope"] is None


def test_trend():
    # tau = 100 - 2 x_l with 1 s errors at x_l = 10, 20, 30: slope -2 +- 1/sqrt(200) = 0.071 (the
    # weighted spread of x about its mean 20 is 100 + 0 + 100), far below 0: falls.
    falling = [(10.0, 80.0, 1.0), (20.0, 60.0, 1.0), (30.0, 40.0, 1.0)]
    v, _, slope, se = gr.rule_trend(falling, -1)
    assert v == A and slope == pytest.approx(-2.0) and se == pytest.approx(1.0 / math.sqrt(200.0))
    assert gr.rule_trend(falling, +1)[0] == D
    # The same line with 10 s errors: 0.71 per unit, 2.8 of them: not beyond 3.
    assert gr.rule_trend([(x, t, 10.0) for x, t, _ in falling], -1)[0] == U
    assert gr.rule_trend(falling[:2], -1)[0] == U                        # two points
    assert gr.rule_trend(falling[:2] + [(30.0, 40.0, None)], -1)[0] == U  # one seed: no error


def test_seeds_for_a_trend():
    # Slope 1.9 +- 1.2 at 3 seeds: a seed's sd 1.2 sqrt(3) = 2.08; 3 s.e. below 1.9 needs
    # n > (3 x 2.08 / 1.9)^2 = 10.8: 11 seeds per position, 8 more at each of 6 positions (48
    # runs), at 0.5 core-hours a run 24 core-hours.
    assert gr.seeds_to_place(1.9, 1.2, 3, (0.0,), gr.K_SIGNIFICANT) == 11
    st = types.SimpleNamespace(runs={f"p{k}": [{"summary": {"wall_time_s": 1800.0}}] * 3 for k in range(6)})
    why = gr.Report.seeds_for_slope(st, 1.9, 1.2)
    assert "about 11 seeds per position" in why and "48 runs more" in why and "about 24 core-hours" in why
    assert gr.Report.seeds_for_slope(st, 0.0, 1.2) == ""  # a flat slope: no number of seeds


def test_weighted_line_weights_by_the_errors():
    # Three points, the middle one 10 times as precise: weights 1, 100, 1 (errors 1, 0.1, 1).
    # By hand: mean x = (0 + 100 + 2) / 102 = 1, mean y = (0 + 100 * 1 + 4) / 102 = 104 / 102;
    # Sxx = 1 + 0 + 1 = 2; Sxy = (-1)(0 - 104/102) + 0 + (1)(4 - 104/102) = 4: slope 2, s.e. 1/sqrt(2)
    # before scaling; chi^2 = (0 - (104/102 - 2))^2 + 100 (1 - 104/102)^2 + (4 - (104/102 + 2))^2
    # = 0.961 + 0.038 + 0.961 = 1.96 over n - 2 = 1, so the errors scale by sqrt(1.96)).
    slope, se, predict = gr.weighted_line([0.0, 1.0, 2.0], [0.0, 1.0, 4.0], [1.0, 0.1, 1.0])
    my = 104.0 / 102.0
    chi2 = (0 - (my - 2)) ** 2 + 100 * (1 - my) ** 2 + (4 - (my + 2)) ** 2
    assert slope == pytest.approx(2.0, rel=1e-12)
    assert se == pytest.approx(math.sqrt(chi2 / 1.0) / math.sqrt(2.0), rel=1e-12)
    # At x = 3 (2 from the weighted mean): my + 2 slope, variance scale (1/102 + 4/2).
    y, ye = predict(3.0)
    assert y == pytest.approx(my + 4.0, rel=1e-12)
    assert ye == pytest.approx(math.sqrt(chi2 * (1.0 / 102 + 2.0)), rel=1e-12)
    assert gr.weighted_line([1.0, 1.0, 1.0], [0.0, 1.0, 2.0], [1.0, 1.0, 1.0]) is None   # one x: no slope


def test_rate_rule_without_errors_says_why():
    pts = [(g, 100.0 * g ** -0.5, 3.0 * g ** -0.5) for g in (0.5, 1.0, 2.0)]
    # The largest Gamma with a tau but no error (a seed censored): no saturation verdict, no crash.
    v, _, parts = gr.rule_rate_linear_then_saturating(pts + [(10.0, 53.6, None)])
    assert (v, parts["linear"], parts["saturates"]) == (D, D, U)
    assert "without an error" in parts["why"]["saturates"] and "below the range" in parts["why"]["linear"]
    # A low drive without an error: no slope at all.
    v, _, parts = gr.rule_rate_linear_then_saturating(pts[:2] + [(2.0, 70.0, None), (10.0, 30.0, 1.0)])
    assert v == U and parts["slope"] is None and "without a tau error" in parts["why"]["linear"]
    # Only drives below LOW_GAMMA: the saturation part says there is none above.
    v, _, parts = gr.rule_rate_linear_then_saturating(pts)
    assert parts["saturates"] == U and "no drive at or above" in parts["why"]["saturates"]


def fig10_dir(tmp_path, taus, scaled=None, configs=True):
    """A synthetic fig10 study: {Gamma: (tau median, tau_stderr of the mean or "")}, three
    segregated seeds each, eps 0.30, A = 3 mm (f from Gamma), v0 = 0.1 m/s at every drive; with
    `scaled` ({Gamma: (tau, tau_stderr)}) also fig10v, v0 = 0.1 m/s x f / 6.45 Hz (taus None:
    fig10v alone). Each run reaches |eps_1| = 0.1 at tau / 2 on average over its seeds (1, 2, 3:
    2 % below, at, above). configs False: no run has a config.toml."""
    root = tmp_path / "reproduce"
    root.mkdir(parents=True)
    studies = [("fig10_eps_tau_vs_gamma", taus, lambda f: 0.1)] if taus else []
    if scaled:
        studies.append(("fig10v_initial_speed_scaled", scaled, lambda f: 0.1 * f / 6.45))
    (root / "reproduce.json").write_text(json.dumps({"mode": "full", "build": "test", "studies": [
        {"name": name, "points": len(t), "seeds": 3, "runs": 3 * len(t)} for name, t, _ in studies]}))
    for name, table, v0 in studies:
        st = root / name
        points, stats, results = [], [], []
        for k, (gamma, (tau, tau_se)) in enumerate(sorted(table.items())):
            p = f"p{k:03d}"
            f = 6.45 * math.sqrt(gamma / 0.5)
            points.append({"point": p, "values": {"drive.frequency": str(f)}})
            stats.append({"point": p, "runs": 3, "segregated_runs": 3, "not_segregated_runs": 0, "not_resolved_runs": 0,
                          "still_changing_runs": 0, "eps_mean": 0.30, "eps_stderr": 0.002, "eps_raw_mean": 0.30,
                          "eps_raw_stderr": 0.002, "tau_median": tau, "tau_stderr": tau_se, "tau_lower_bound": ""})
            for seed in (1, 2, 3):
                results.append({"point": p, "seed": seed})
                run = st / "runs" / p / f"s{seed}"
                run.mkdir(parents=True)
                (run / "summary.json").write_text(json.dumps({
                    "N": 2400, "simulated_time": 600.0, "drive": {"Gamma": gamma, "amplitude": 0.003, "frequency": f},
                    "segregation": {"verdict": "segregated", "eps_raw": 0.3, "tau": tau,
                                    "development": [{"level": 0.1, "time": tau / 2 * (1 + 0.02 * (seed - 2))}]}}))
                if configs:
                    (run / "config.toml").write_text(f"[particles]\ninitial_speed = {v0(f)!r}\n")
                (run / "timeseries.csv").write_text("t,eps_1\n0,0\n1,0.1\n2,0.3\n")
        (st / "points.json").write_text(json.dumps(points))
        write_csv(st / "points.csv", stats)
        write_csv(st / "results.csv", results)
    return str(root)


def test_initial_speed_row(tmp_path):
    # fig10 (fixed v0): tau = 150 s / Gamma^0.25; fig10v (v0 in proportion to f) from Gamma = 1
    # on: fig10's tau at Gamma = 0.5 scaled by (Gamma / 0.5)^-0.5, the zero-g scaling. The row
    # takes Gamma = 0.5 from fig10 (the same v0 per hertz there) and no other fig10 drive, and
    # finds the exponents 0.5 (tau), 0.5 (escape and growth: each tau / 2) and 0.25 for fig10.
    gammas = (0.5, 1.0, 2.0, 5.0, 10.0)
    taus = {g: (150.0 * g ** -0.25, 0.02 * 150.0 * g ** -0.25) for g in gammas}
    t05 = taus[0.5][0]
    scaled = {g: (t05 * (g / 0.5) ** -0.5, 0.02 * t05 * (g / 0.5) ** -0.5) for g in gammas[1:]}
    r = gr.Report(fig10_dir(tmp_path, taus, scaled))
    r.fig10()
    row = next(x for x in r.rows if x[0] == "Fig. 10 (granseg, v0 ∝ f)")
    assert row[4] == gr.INFO
    assert "Γ = 0.5 (fig10's): tau" in row[2] and "Γ = 1 (fig10's)" not in row[2]
    assert row[2].count("Γ = ") == 5  # the five drives
    for name in ("tau", "escape", "growth"):
        assert f"1/{name} ∝ Γ^0.5 ± 0.0" in row[2]
    assert "fig10's (v0 = 0.1 m/s at every drive, Γ^0.25 ± 0.0" in row[2] and "): +0.25 ± 0.01" in row[2]
    assert "the zero-g scaling's 0.5: +0.00 ± 0.01 (0.0 s.e.)" in row[2]
    # Without fig10v the row says so.
    r = gr.Report(fig10_dir(tmp_path / "b", taus))
    r.fig10()
    assert next(x for x in r.rows if x[0] == "Fig. 10 (granseg, v0 ∝ f)")[4] == gr.NOT_RUN

    def row_of(report):
        report.fig10()
        return next(x for x in report.rows if x[0] == "Fig. 10 (granseg, v0 ∝ f)")[2]

    # A drive with a censored seed (a tau, no error) is shown and left out of the fits, which
    # keep the other four drives.
    censored = dict(scaled)
    censored[2.0] = (censored[2.0][0], "")
    text = row_of(gr.Report(fig10_dir(tmp_path / "c", taus, censored)))
    assert "a seed censored; not fitted" in text and "1/tau ∝ Γ^0.5 ± 0.0" in text and "(4 drives;" in text
    # No config.toml: no v0 per hertz, so no shared drive; the row says why, and does not crash.
    text = row_of(gr.Report(fig10_dir(tmp_path / "d", taus, scaled, configs=False)))
    assert "do not all record their initial speed" in text and "(fig10's)" not in text and "(4 drives)" in text
    # fig10v alone (neither fig10 nor fig10b run): the row is still written.
    text = row_of(gr.Report(fig10_dir(tmp_path / "e", None, scaled)))
    assert "1/tau ∝ Γ^0.5 ± 0.0" in text and "fig10's" not in text


def test_fig10_rate_row_from_a_synthetic_table(tmp_path):
    # tau = 150 s / sqrt(Gamma), the zero-g scaling, with 2 % errors (tau_stderr is the mean's;
    # the median's is 1.25 times it): slope 0.5, far below 0.7, so the row differs, and says why.
    taus = {g: (150.0 / math.sqrt(g), 0.02 * 150.0 / math.sqrt(g) / gr.MEDIAN_SE_FACTOR)
            for g in (0.5, 1.0, 2.0, 5.0, 10.0)}
    r = gr.Report(fig10_dir(tmp_path / "a", taus))
    r.fig10()
    row = next(x for x in r.rows if x[1].startswith("zero g: 1/tau"))
    assert row[4] == D
    assert "Γ^0.5 ± 0.0" in row[2] and "below the range" in row[5]
    # The largest Gamma with a censored seed (tau but no error): the row is built, not a crash, and
    # the saturation part says it has no error.
    taus[10.0] = (47.4, "")
    r = gr.Report(fig10_dir(tmp_path / "b", taus))
    r.fig10()
    row = next(x for x in r.rows if x[1].startswith("zero g: 1/tau"))
    assert row[4] == D and "without an error" in row[5]


def test_tau_split():
    def run(tau, t01):
        return {"segregation": {"tau": tau, "development": [{"level": 0.1, "time": t01}, {"level": 0.2, "time": 1e9}]}}
    # Two runs split (escape 40 and 60, growth 60 and 40: means 50 +- 10 each); a run without tau
    # and one whose tau comes before the level are left out.
    (esc, esc_se, n), (grow, grow_se, m) = gr.tau_split(
        [run(100.0, 40.0), run(100.0, 60.0), {"segregation": {"tau": None, "development": []}}, run(30.0, 35.0)])
    assert (n, m) == (2, 2)
    assert esc == pytest.approx(50.0) and grow == pytest.approx(50.0)
    assert esc_se == pytest.approx(10.0) and grow_se == pytest.approx(10.0)  # sd 14.14 / sqrt(2)


def fig4_seeds_dir(tmp_path, profiles, count=2000):
    """A synthetic fig4 study with one count and one run per profile (a seed each)."""
    root = tmp_path / "reproduce"
    st = root / "fig4_density_profiles"
    st.mkdir(parents=True)
    (root / "reproduce.json").write_text(json.dumps({"mode": "full", "build": "test", "studies": [
        {"name": "fig4_density_profiles", "points": 1, "seeds": len(profiles), "runs": len(profiles)}]}))
    (st / "points.json").write_text(json.dumps([{"point": "p000", "values": {"particles.count": str(count)}}]))
    write_csv(st / "results.csv", [{"point": "p000", "particles.count": count, "seed": k + 1} for k in range(len(profiles))])
    write_csv(st / "points.csv", [{"point": "p000", "particles.count": count, "runs": len(profiles)}])
    for k, fraction in enumerate(profiles):
        run = st / "runs" / "p000" / f"s{k + 1}"
        run.mkdir(parents=True)
        (run / "summary.json").write_text(json.dumps({"N": count, "simulated_time": 60.0, "profile": {
            "fraction": fraction, "fraction_stderr": [0.001] * len(fraction), "slab_width": 0.004, "slabs": len(fraction)}}))
    return str(root)


def r_squared(fraction):
    """R² of ln(fraction) against the slab centres (mm), the piston's slab left out: from Python's
    statistics module, independently of the report's own fit."""
    xs = [(i + 0.5) * 4.0 for i in range(len(fraction) - 1)]
    return statistics.correlation(xs, [math.log(f) for f in fraction[:-1]]) ** 2


def distorted(length, a):
    """An exponential of decay length [mm] times 1 + a sin(x / 6 mm): R² falls as a grows."""
    return [math.exp(-(i + 0.5) * 4.0 / length) * (1.0 + a * math.sin((i + 0.5) * 4.0 / 6.0)) for i in range(20)]


def amplitude_for(r2, length=20.0):
    lo, hi = 0.0, 0.9   # R² falls from 1 to 0.73 as a grows over this range
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if r_squared(distorted(length, mid)) > r2 else (lo, mid)
    return 0.5 * (lo + hi)


def near_exponential_row(tmp_path, profiles):
    r = gr.Report(fig4_seeds_dir(tmp_path, profiles))
    r.fig4()
    return next(x for x in r.rows if x[1].startswith("N >= 1000"))


def test_fig4_near_exponential_is_judged_per_seed(tmp_path):
    # Exact exponentials (R² = 1 in every seed): agrees.
    assert near_exponential_row(tmp_path / "a", [distorted(L, 0.0) for L in (18.0, 20.0, 22.0)])[4] == A
    # Seeds at R² 0.76, 0.78, 0.80 (mean 0.78 +- 0.012): far below 0.90, differs.
    seeds = [distorted(20.0, amplitude_for(q)) for q in (0.76, 0.78, 0.80)]
    assert [round(r_squared(f), 3) for f in seeds] == [0.76, 0.78, 0.80]
    assert near_exponential_row(tmp_path / "b", seeds)[4] == D
    # Seeds at R² 0.895, 0.900, 0.905: the mean 0.900 +- 0.003 straddles 0.90, not resolved, and
    # the row says how many seeds would place it.
    row = near_exponential_row(tmp_path / "c", [distorted(20.0, amplitude_for(q)) for q in (0.895, 0.900, 0.905)])
    assert row[4] == U and "within errors of 0.9" in row[5]
    # A profile rising towards the piston in one seed: not "denser at the cool end", differs.
    rising = list(reversed(distorted(20.0, 0.0)))
    assert near_exponential_row(tmp_path / "d", [distorted(20.0, 0.0), distorted(20.0, 0.0), rising])[4] == D


def test_steady_window_traffic_is_the_crossing_rate_over_the_steady_interval(tmp_path):
    """Cumulative counts growing at 3 /s one way and 2 /s the other give 5 /s over the steady
    interval, whatever the rows' spacing (the last row here spans half an interval); bursts of
    crossings in the row spacing just before the interval's start and just after its end count
    for nothing; a row a little off the start (the file's rounding) is still the start; a run
    without the interval or the counts gives None."""
    times = [0.5 * k for k in range(20)] + [9.75]

    def write(burst_before=0.0, burst_after=0.0, shift=0.0):
        with open(tmp_path / "timeseries.csv", "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["t", "N_1", "crossings_12", "crossings_21"])
            for t in times:
                extra = (burst_before if t >= 5.0 else 0.0) + (burst_after if t > 9.0 else 0.0)
                w.writerow([t + (shift if t == 5.0 else 0.0), 100, 3 * t + 7 + extra, 2 * t])

    run = {"dir": str(tmp_path), "summary": {"dt": 1e-3, "steady_interval": {"start": 5.0, "end": 9.75}}}
    write()
    assert gr.steady_window_traffic(run) == pytest.approx(5.0, rel=1e-12)
    write(burst_before=1000.0)  # between t = 4.5 and the start at 5.0
    assert gr.steady_window_traffic(run) == pytest.approx(5.0, rel=1e-12)
    end_early = {"dir": str(tmp_path), "summary": {"dt": 1e-3, "steady_interval": {"start": 5.0, "end": 9.0}}}
    write(burst_after=1000.0)  # after the end at 9.0
    assert gr.steady_window_traffic(end_early) == pytest.approx(5.0, rel=1e-12)
    write(shift=-1e-4)  # the start's row written a tenth of a step early
    assert gr.steady_window_traffic(run) == pytest.approx((3 * 9.75 - 3 * 5.0 + 2 * 9.75 - 2 * 5.0) / (9.75 - (5.0 - 1e-4)),
                                                           rel=1e-12)
    assert gr.steady_window_traffic({"dir": str(tmp_path), "summary": {}}) is None
    with open(tmp_path / "timeseries.csv", "w", newline="") as f:
        f.write("t,N_1\n0,100\n1,100\n")
    assert gr.steady_window_traffic(run) is None


def write_counts(path, times, n1, n2, c12, c21):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t", "N_1", "N_2", "eps_1", "crossings_12", "crossings_21"])
        for row in zip(times, n1, n2, c12, c21):
            t, a, b, x, y = row
            w.writerow([t, a, b, (a - 0.5 * (a + b)) / (a + b), x, y])


def test_window_rate_samples_charge_each_interval_to_the_count_it_leaves(tmp_path):
    """Each pair of rows gives one rate per compartment: that interval's crossings out of it per
    second, charged to its count at the interval's start; rows outside the steady interval give
    nothing."""
    write_counts(tmp_path / "timeseries.csv", [0.0, 1.0, 1.5, 2.5], [10, 12, 9, 9], [10, 8, 11, 11],
                 [0, 3, 4, 4], [0, 5, 5, 7])
    run = {"dir": str(tmp_path), "summary": {"dt": 1e-3, "steady_interval": {"start": 1.0, "end": 2.5}}}
    assert gr.window_rate_samples(run) == [(12, 2.0), (8, 0.0), (9, 0.0), (11, 2.0)]
    whole = {"dir": str(tmp_path), "summary": {"dt": 1e-3, "steady_interval": {"start": 0.0, "end": 2.5}}}
    assert gr.window_rate_samples(whole)[:2] == [(10, 3.0), (10, 5.0)]


def test_even_state_relaxation_recovers_eq10s_restoring_rate(tmp_path):
    """Counts made by Eq. 10 itself: in each 0.05 s interval, Poisson crossings out of each
    compartment at F(n) = a + b (n - N/2) of its count at the interval's start (N = 1000, a = 40
    /s, b = 0.02 /s per particle: restoring rate 2b = 0.04 /s, stationary sd sqrt(a / 2b) = 32
    particles). Over 7800 s (310 relaxation times) the drift estimate and the
    fluctuation-dissipation one a / var each have a relative standard error of about
    sqrt(1 / (b T)) = 8 % (the variance of an Ornstein-Uhlenbeck count): both within 25 % (3
    s.e.) of 2b, the level within 1 % of a. A count that does not move gives None; a missing
    column gives None, not an error."""
    np = pytest.importorskip("numpy")
    rng = np.random.default_rng(12345)
    n_total, a, b, dt, steps = 1000, 40.0, 0.02, 0.05, 160000
    n1 = np.empty(steps + 1, dtype=np.int64)
    c12 = np.zeros(steps + 1, dtype=np.int64)
    c21 = np.zeros(steps + 1, dtype=np.int64)
    n1[0] = n_total // 2
    for k in range(steps):
        out1 = rng.poisson((a + b * (n1[k] - n_total / 2)) * dt)
        out2 = rng.poisson((a + b * (n_total - n1[k] - n_total / 2)) * dt)
        n1[k + 1] = n1[k] - out1 + out2
        c12[k + 1] = c12[k] + out1
        c21[k + 1] = c21[k] + out2
    times = [round(k * dt, 10) for k in range(steps + 1)]
    write_counts(tmp_path / "timeseries.csv", times, n1.tolist(), (n_total - n1).tolist(), c12.tolist(), c21.tolist())
    run = {"dir": str(tmp_path), "summary": {"dt": 1e-4, "steady_interval": {"start": 200.0, "end": steps * dt}}}
    fit = gr.even_state_relaxation(run)
    assert fit["rate"] == pytest.approx(2 * b, rel=0.25)
    assert fit["rate_fd"] == pytest.approx(2 * b, rel=0.25)
    assert fit["level"] == pytest.approx(a, rel=0.01)
    assert fit["duration"] == pytest.approx(steps * dt - 200.0)
    frozen = tmp_path / "frozen"
    frozen.mkdir()
    write_counts(frozen / "timeseries.csv", [0.0, 1.0, 2.0], [500, 500, 500], [500, 500, 500], [0, 1, 2], [0, 1, 2])
    still = {"dir": str(frozen), "summary": {"dt": 1e-3, "steady_interval": {"start": 0.0, "end": 2.0}}}
    assert gr.even_state_relaxation(still) is None
    with open(frozen / "timeseries.csv", "w") as f:
        f.write("t,N_1,N_2,crossings_12\n0,500,500,0\n1,501,499,1\n2,499,501,3\n")
    assert gr.even_state_relaxation(still) is None
    assert gr.window_rate_samples(still) is None


def test_table_at_interpolates_a_flux_table_with_its_errors():
    rows = [{"N": "600", "rate": "49.0", "rate_stderr": "1.0"}, {"N": "700", "rate": "47.0", "rate_stderr": "2.0"}]
    assert gr.table_at(rows, 650) == pytest.approx((48.0, math.hypot(0.5, 1.0)))
    assert gr.table_at(rows, 700) == pytest.approx((47.0, 2.0))
    assert gr.table_at(rows, 750) is None


def test_zero_crossing_of_a_falling_rate():
    """rate = 0.001 (1500 - N) exactly: the line reaches 0 at 1500 with no error; a scatter of
    +-0.001 about it leaves the zero within its s.e.-sized neighbourhood; a flat rate, or two N
    only, give None."""
    exact = [(n, 0.001 * (1500 - n)) for n in (800, 1000, 1200, 1300) for _ in range(2)]
    n0, n0_se, slope, slope_se = gr.zero_crossing(exact)
    assert n0 == pytest.approx(1500.0) and n0_se == pytest.approx(0.0, abs=1e-6)
    assert slope == pytest.approx(-0.001)
    noisy = [(n, 0.001 * (1500 - n) + (0.001 if k else -0.001)) for n in (800, 1000, 1200, 1300) for k in range(2)]
    n0, n0_se, _, _ = gr.zero_crossing(noisy)
    assert n0 == pytest.approx(1500.0, abs=1.0) and 0 < n0_se < 100
    assert gr.zero_crossing([(n, 0.02 + (0.001 if k else -0.001)) for n in (800, 1000, 1200) for k in range(2)]) is None
    assert gr.zero_crossing([(n, 0.001 * (1500 - n)) for n in (800, 1000) for _ in range(3)]) is None


def test_even_state_rows_take_only_runs_resolved_as_not_segregated(tmp_path):
    """A segregated or not resolved run never enters the even state's relaxation; an N left with
    a single even run is named, not dropped silently; an N with none (segregated) is neither."""
    def run(name, verdict, drift):
        d = tmp_path / name
        d.mkdir()
        n1 = [500 + (20 if k % 2 else -20) * drift ** k for k in range(40)]
        write_counts(d / "timeseries.csv", [0.1 * k for k in range(40)], n1, [1000 - v for v in n1],
                     [3 * k for k in range(40)], [3 * k for k in range(40)])
        return {"dir": str(d), "summary": {"dt": 1e-3, "steady_interval": {"start": 0.0, "end": 3.9},
                                           "segregation": {"verdict": verdict}}}
    st = types.SimpleNamespace(runs={"p0": [run("a", "not segregated", 0.9), run("b", "not segregated", 0.8),
                                             run("c", "segregated", 1.0)],
                                      "p1": [run("d", "not segregated", 0.9), run("e", "not resolved", 0.9)],
                                      "p2": [run("f", "segregated", 1.0), run("g", "segregated", 1.0)]},
                               value=lambda p, key: {"p0": 1000.0, "p1": 1200.0, "p2": 1500.0}[p])
    rows, short = gr.Report.even_state_rows(st, ["p0", "p1", "p2"])
    assert [n for n, _ in rows] == [1000.0] and len(rows[0][1]) == 2
    assert short == [1200.0]
