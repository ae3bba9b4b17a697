#!/usr/bin/env python3
"""The reproduction report of a `granseg reproduce` directory.

    /usr/bin/python3 python/granseg_report.py DIR     (granseg reproduce calls it)
    /usr/bin/python3 python/granseg_report.py DIR --calibrated CAL

Reads DIR/reproduce.json and each study's tables (results.csv, points.csv, flux.csv, the flux
model's bifurcation.csv) and run directories (summary.json, profile.csv, timeseries.csv), which
granseg wrote; it computes no physical quantity of its own beyond fits to those numbers (the
decay length of a profile, the exponent of 1/tau against Gamma), the window's flux averaged
over a run's steady interval from its crossing counts (steady_window_traffic), and the double
cell's even state from the same counts (even_state_relaxation: the count's relaxation rate and
the window's rate out of a compartment, the row Fig. 9 (granseg)). Writes:
  DIR/figures/*.png   one figure per paper figure, drawn like the paper's
  DIR/report.md       the figures, and a table: each result of the paper (physics brief,
                      section 6), the value granseg measured with its uncertainty, the rule that
                      turns it into a verdict (with its tolerance), the verdict (agrees /
                      differs / not resolved) and the likely reason where it differs, or what it
                      would take to resolve it.
The rules are the functions rule_* below (tests/python/test_report_verdicts.py tests each):
every one uses the measurement's uncertainty and says *not resolved* rather than *agrees* when
the evidence cannot tell (runs too short, still changing, censored, a single seed where the
scatter over seeds is the error).
A study that is missing (not run, --only) gives "not run" rows and no figure.
--calibrated CAL: CAL is another reproduction directory, typically `granseg reproduce --only ...
--set KEY=VALUE` with a calibrated preset's values; each result it ran gets a second row,
"calibrated (KEY=VALUE)", under the default's, judged by the same rules (CAL's figures are
written into CAL/figures/, not linked).
"""
import csv
import json
import math
import statistics
import os
import sys
import tomllib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
# The centred running mean the tau definition uses (display only; tau itself comes from granseg).
from granseg_plot import running_mean  # noqa: E402

COLORS = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#17becf"]
AGREES, DIFFERS, UNRESOLVED, NOT_RUN, INFO = "agrees", "differs", "not resolved", "not run", "measured"
SENSITIVITY_CLAIM = "eps and tau of the SJ-10 case against the contact stiffness and dt (not in the paper)"
# Why Eq. 10 fed with the single cell's F(N) misses the double cell's eps (measured apart from
# the reproduction: docs/model.md, "A compartment of the double cell is not the single cell").
MODEL_PREMISE_REASON = ("likely the window's mixing of the two gases: the dense compartment runs hotter than a "
                        "single cell at its count (1.65-1.89x at N = 2000, 2.8-3.1x next to the window; "
                        "docs/model.md), which Eq. 10's F(N) of an isolated cell leaves out")
SLIDING = 5.0  # [s] sliding mean of |eps_1| used by the brief's tau definition (display only)


# ---------------------------------------------------------------------------------------------
# Reading what granseg wrote


def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def number(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return None


def read_columns(path):
    rows = read_rows(path)
    cols = {k: [] for k in (rows[0].keys() if rows else [])}
    for r in rows:
        for k, v in r.items():
            cols[k].append(number(v))
    return cols


class Study:
    """One study directory: its points (swept values) and, per point, its runs (one per seed)."""

    def __init__(self, root, name):
        self.name = name
        self.dir = os.path.join(root, name)
        results = os.path.join(self.dir, "results.csv")
        # A study with no finished run (an interim report's tables list none) counts as not run.
        self.ok = os.path.exists(results) and bool(read_rows(results))
        self.points, self.stats, self.runs, self._initial_speed = [], {}, {}, {}
        if not self.ok:
            return
        with open(os.path.join(self.dir, "points.json")) as f:
            self.points = json.load(f)
        for r in read_rows(os.path.join(self.dir, "points.csv")):
            self.stats[r["point"]] = r
        for r in read_rows(os.path.join(self.dir, "results.csv")):
            run_dir = os.path.join(self.dir, "runs", r["point"], "s" + r["seed"])
            with open(os.path.join(run_dir, "summary.json")) as f:
                summary = json.load(f)
            self.runs.setdefault(r["point"], []).append({"row": r, "dir": run_dir, "summary": summary})

    def values(self, point):
        return next(p["values"] for p in self.points if p["point"] == point)

    def value(self, point, key):
        v = self.values(point)[key]
        n = number(v)
        return n if n is not None else v

    def initial_speed(self, point):
        """particles.initial_speed of the point's runs [m/s], from its first run's config.toml
        (a value the study may not sweep), or None without one."""
        if point not in self._initial_speed:
            path = os.path.join(self.runs[point][0]["dir"], "config.toml") if self.runs.get(point) else ""
            v0 = None
            if os.path.exists(path):
                with open(path, "rb") as f:
                    v0 = tomllib.load(f).get("particles", {}).get("initial_speed")
            self._initial_speed[point] = v0
        return self._initial_speed[point]

    def stat(self, point, key):
        """A number of points.csv (None when empty)."""
        return number(self.stats.get(point, {}).get(key))

    def eps(self, point):
        """(eps, its error, evidence): eps is the mean over the seeds that measured a steady value
        (points.csv eps_mean), its error the standard error over them, or with one seed that
        seed's block error of eps_raw; evidence is Evidence for the point."""
        ev = self.evidence(point)
        err = self.stat(point, "eps_stderr")
        if err is None:
            runs = self.runs.get(point, [])
            err = runs[0]["summary"]["segregation"].get("eps_raw_stderr") if len(runs) == 1 else None
        return self.stat(point, "eps_mean"), err, ev

    def tau(self, point):
        """(tau median over the seeds or None, its standard error when no run is censored, lower
        bound when more than half are censored). points.csv's tau_stderr is the mean's; the
        median's is sqrt(pi/2) = 1.25 times it for normal scatter (its large-sample efficiency)."""
        err = self.stat(point, "tau_stderr")
        return (self.stat(point, "tau_median"), None if err is None else MEDIAN_SE_FACTOR * err,
                self.stat(point, "tau_lower_bound"))

    def evidence(self, point):
        runs = self.runs.get(point, [])
        reasons = [r["summary"]["segregation"].get("not_resolved_reason") for r in runs]
        return Evidence(runs=len(runs),
                        segregated=int(self.stat(point, "segregated_runs") or 0),
                        not_segregated=int(self.stat(point, "not_segregated_runs") or 0),
                        not_resolved=int(self.stat(point, "not_resolved_runs") or 0),
                        still_changing=int(self.stat(point, "still_changing_runs") or 0),
                        duration=runs[0]["summary"]["simulated_time"] if runs else None,
                        reason=next((r for r in reasons if r), ""))

    def duration(self):
        for runs in self.runs.values():
            return runs[0]["summary"]["simulated_time"]
        return None


def series(run, column):
    path = os.path.join(run["dir"], "timeseries.csv")
    if not os.path.exists(path):
        return [], []
    cols = read_columns(path)
    return cols["t"], cols[column]


def steady_rows(run):
    """timeseries.csv's columns and the indices of its rows inside the run's steady interval
    (summary.json's steady_interval), rows matched within a quarter step (summary.json's dt; the
    file's 10 significant digits round the times); None where the run has no such interval, no
    crossing counts or fewer than two rows inside it."""
    summary = run["summary"]
    si = summary.get("steady_interval") or {}
    start, end = si.get("start"), si.get("end")
    path = os.path.join(run["dir"], "timeseries.csv")
    if start is None or end is None or not end > start or not os.path.exists(path):
        return None
    cols = read_columns(path)
    if "crossings_12" not in cols or not cols["t"]:
        return None
    slack = 0.25 * summary.get("dt", 0.0)
    inside = [k for k, v in enumerate(cols["t"]) if start - slack <= v <= end + slack]
    return (cols, inside) if len(inside) >= 2 else None


def steady_window_traffic(run):
    """The window's crossings per second, both ways, over the run's steady interval: the brief's
    flux flux_12 + flux_21 averaged over it, from the cumulative crossing counts of
    timeseries.csv between its rows at the interval's start and end (its last row may span fewer
    steps than an interval, which the counts handle exactly). None where steady_rows has none."""
    found = steady_rows(run)
    if found is None:
        return None
    cols, inside = found
    t = cols["t"]
    a, b = inside[0], inside[-1]
    counted = [cols["crossings_12"][k] + cols["crossings_21"][k] for k in (a, b)]
    return (counted[1] - counted[0]) / (t[b] - t[a])


def window_rate_samples(run, group=1):
    """The double cell's own window flux against the count it leaves, over the steady interval:
    for each span of `group` consecutive row intervals, the crossings out of a compartment per
    second (the difference of the cumulative crossings_12, resp. crossings_21) and that
    compartment's count at the span's first row (N_1, resp. N_2: the count the crossings leave
    from, not the one they make), both compartments: a list of (count, rate). Eq. 10's F(N) is
    this rate as a function of the count alone. None where steady_rows has none or a column is
    missing or empty."""
    found = steady_rows(run)
    if found is None or not count_columns_complete(*found):
        return None
    cols, inside = found
    t = cols["t"]
    samples = []
    for a, b in zip(inside[::group], inside[group::group]):
        span = t[b] - t[a]
        if span > 0:
            samples.append((cols["N_1"][a], (cols["crossings_12"][b] - cols["crossings_12"][a]) / span))
            samples.append((cols["N_2"][a], (cols["crossings_21"][b] - cols["crossings_21"][a]) / span))
    return samples


def count_columns_complete(cols, inside):
    names = ("t", "N_1", "N_2", "crossings_12", "crossings_21")
    return all(n in cols for n in names) and all(cols[n][k] is not None for n in names for k in inside)


def even_state_relaxation(run):
    """How a run that stays even holds its count there, over the steady interval (x = N_1 - N/2):
    - level: the crossings out of a compartment per second, both compartments' mean (that of
      window_rate_samples), Eq. 10's F(N/2);
    - rate: the count's relaxation rate, the least-squares drift -sum x dx / (sum x^2 dt) of each
      row interval's change dx against x at its start: Eq. 10 linearized about N/2 has dx/dt =
      -2 F'(N/2) x, so rate = 2 F'. Any stationary count has rate > 0 (it is the even state's
      stability, the verdict itself, not an independent test of it); its size says how fast the
      even state forgets a fluctuation, and it falls to 0 at the critical N (critical slowing);
    - rate_fd: the same from fluctuation-dissipation, level / var(x): Poisson crossings both
      ways (variance 2F per second) against the restoring rate give var = F / rate. Crossings in
      bursts inflate var and lower rate_fd (measured on fig9's runs: var(dx) / crossings = 1.02
      over 0.05 s, 1.2-1.3 over 1-5 s).
    Returns dict(level, rate, rate_fd, duration) or None (no rows, no spread of the count)."""
    found = steady_rows(run)
    if found is None or not count_columns_complete(*found):
        return None
    cols, inside = found
    t, n1 = cols["t"], cols["N_1"]
    half = 0.5 * (n1[inside[0]] + cols["N_2"][inside[0]])
    sxx = sxd = 0.0
    for a, b in zip(inside, inside[1:]):
        x = n1[a] - half
        sxx += x * x * (t[b] - t[a])
        sxd += x * (n1[b] - n1[a])
    first, last = inside[0], inside[-1]
    duration = t[last] - t[first]
    crossed = (cols["crossings_12"][last] - cols["crossings_12"][first]
               + cols["crossings_21"][last] - cols["crossings_21"][first])
    var = statistics.fmean([(n1[k] - half) ** 2 for k in inside[:-1]])
    if sxx <= 0 or var <= 0 or duration <= 0:
        return None
    level = 0.5 * crossed / duration
    return {"level": level, "rate": -sxd / sxx, "rate_fd": level / var, "duration": duration}


def fmt(v, err=None, digits=3):
    if v is None:
        return "–"
    if err is None or err == 0:
        return f"{v:.{digits}g}"
    return f"{v:.{digits}g} ± {err:.2g}"


# ---------------------------------------------------------------------------------------------
# The verdict rules. Each takes numbers with their standard errors and returns (verdict, rule
# text); the rule text goes into the report's row, so every verdict states its tolerance.

K_INTERVAL = 2.0       # a value lies inside (outside) a range when its ±2 standard error interval does
MEDIAN_SE_FACTOR = math.sqrt(math.pi / 2)  # a median's standard error over the mean's (normal scatter)
K_SIGNIFICANT = 3.0    # a difference is significant beyond 3 combined standard errors
THREE_SIGMA_TAIL = math.erfc(3 / math.sqrt(2))  # two-sided normal probability beyond 3 sigma (0.27 %)
MIN_SEEDS = 2          # eps and tau claims need the scatter over seeds: at least this many
NEAR_UNIFORM_RATIO = 1.5  # "near-uniform": first/last slab ratio within [1/1.5, 1.5]
EXPONENTIAL_R2 = 0.9      # "near-exponential": R² of the line through ln(fraction) at least this


def rule_interval(value, err, lo, hi, what="value"):
    """agrees when value ± 2 err lies inside [lo, hi]; differs when it lies wholly outside;
    not resolved when it straddles a bound or there is no value or error."""
    rule = f"{what} ± {K_INTERVAL:g} s.e. inside [{lo:.3g}, {hi:.3g}]"
    if value is None or err is None or math.isnan(value):
        return UNRESOLVED, rule
    if lo <= value - K_INTERVAL * err and value + K_INTERVAL * err <= hi:
        return AGREES, rule
    if value + K_INTERVAL * err < lo or value - K_INTERVAL * err > hi:
        return DIFFERS, rule
    return UNRESOLVED, rule


def ratio_with_error(a, ea, b, eb):
    """a / b with the first-order propagated error; (None, None) when b is not positive."""
    if b is None or a is None or b <= 0:
        return None, None
    r = a / b
    rel = math.hypot((ea or 0.0) / a if a else 0.0, (eb or 0.0) / b)
    return r, abs(r) * rel


def rule_near_uniform(first, e_first, last, e_last):
    """ "near-uniform": the ratio of the first to the last slab within [1/1.5, 1.5], by
    rule_interval. An empty last slab makes the ratio unbounded: differs when the first slab
    holds significantly more than nothing, else not resolved."""
    rule = f"first/last slab ratio ± {K_INTERVAL:g} s.e. inside [{1 / NEAR_UNIFORM_RATIO:.3g}, {NEAR_UNIFORM_RATIO:g}]"
    if last is None or last <= 0:
        return (DIFFERS if first and first > K_SIGNIFICANT * (e_first or 0.0) else UNRESOLVED), rule + " (last slab empty)"
    r, er = ratio_with_error(first, e_first, last, e_last)
    return rule_interval(r, er, 1 / NEAR_UNIFORM_RATIO, NEAR_UNIFORM_RATIO, "first/last slab ratio")[0], rule


def rule_exceeds(a, ea, b, eb, what="a exceeds b"):
    """agrees when a - b > 3 combined standard errors; differs when b - a does; not resolved
    in between."""
    rule = f"{what} by more than {K_SIGNIFICANT:g} combined s.e."
    if a is None or b is None or ea is None or eb is None:
        return UNRESOLVED, rule
    s = math.hypot(ea, eb)
    d = a - b
    if s == 0:
        return (AGREES if d > 0 else DIFFERS), rule
    if d > K_SIGNIFICANT * s:
        return AGREES, rule
    if -d > K_SIGNIFICANT * s:
        return DIFFERS, rule
    return UNRESOLVED, rule


def seeds_to_place(value, err, seeds, bounds, k=K_INTERVAL):
    """How many seeds would put value's ±k s.e. interval (k: 2, a range's rule; 3, a
    significance's) clear of the nearest bound, its standard error falling as 1/sqrt(seeds)
    from err at these seeds (None when it sits on a bound or err is unknown)."""
    if err is None or not err > 0 or seeds < 2:
        return None
    d = min(abs(value - b) for b in bounds)
    if d == 0:
        return None
    sd = err * math.sqrt(seeds)
    return max(seeds + 1, math.ceil((k * sd / d) ** 2))


def hours_per_run(runs):
    """The mean wall time of the runs (Study.runs entries) in hours: one run's cost on one core."""
    return sum(r["summary"].get("wall_time_s", 0.0) for r in runs) / len(runs) / 3600.0


def rule_non_monotonic(points):
    """ "F is non-monotonic": points (N, F, s.e.); the highest F exceeds F at the largest N by
    more than 3 combined standard errors (agrees); the highest F at the largest N (differs);
    otherwise not resolved."""
    rule = f"max F exceeds F at the largest N by more than {K_SIGNIFICANT:g} combined s.e."
    if len(points) < 3:
        return UNRESOLVED, rule
    pts = sorted(points)
    k = max(range(len(pts)), key=lambda i: pts[i][1])
    if k == len(pts) - 1:
        return DIFFERS, rule
    return rule_exceeds(pts[k][1], pts[k][2], pts[-1][1], pts[-1][2], "max F exceeds F at the largest N")[0], rule


def rule_independent(values):
    """ "does not depend on x": values [(eps, s.e.)]; the spread (max - min) is below 3 standard
    errors of the spread (agrees), else differs. Fewer than two values: not resolved."""
    rule = f"spread over the values below {K_SIGNIFICANT:g} s.e. of the spread"
    if len(values) < 2 or any(e is None or v is None for v, e in values):
        return UNRESOLVED, rule
    hi = max(values, key=lambda v: v[0])
    lo = min(values, key=lambda v: v[0])
    s = math.hypot(hi[1], lo[1])
    return (AGREES if hi[0] - lo[0] <= K_SIGNIFICANT * s else DIFFERS), rule


def rule_grows(points):
    """ "eps grows with N": points (N, eps, s.e.) sorted by N; no step falls by more than 3
    combined s.e. and the last exceeds the first by more than 3 (agrees); a significant fall
    (differs); otherwise not resolved."""
    rule = f"eps(last) - eps(first) > {K_SIGNIFICANT:g} s.e., no step down by more than {K_SIGNIFICANT:g} s.e."
    if len(points) < 2:
        return UNRESOLVED, rule
    pts = sorted(points)
    for a, b in zip(pts, pts[1:]):
        if rule_exceeds(a[1], a[2], b[1], b[2])[0] == AGREES:
            return DIFFERS, rule
    return (AGREES if rule_exceeds(pts[-1][1], pts[-1][2], pts[0][1], pts[0][2])[0] == AGREES else UNRESOLVED), rule


LOW_GAMMA = 3.0              # "low Gamma" of Fig. 10's rate claim: the drives below this
LINEAR_SLOPE = (0.7, 1.3)    # "1/tau about linear in Gamma": the log-log slope inside this range


def weighted_line(x, y, err):
    """Weighted least squares of y on x, weights 1/err^2. Returns (slope, its s.e., predict) or
    None with fewer than three points, an error missing or zero, or a single x; predict(x) gives the line's
    (value, s.e.) there. The errors are scaled up by sqrt(chi^2 / (n - 2)) when the points scatter
    beyond them (each point's error is its seeds' spread, which a trend's residuals can exceed)."""
    if len(x) < 3 or any(e is None or not e > 0 for e in err):
        return None
    w = [1.0 / e ** 2 for e in err]
    sw = sum(w)
    mx = sum(wi * xi for wi, xi in zip(w, x)) / sw
    my = sum(wi * yi for wi, yi in zip(w, y)) / sw
    sxx = sum(wi * (xi - mx) ** 2 for wi, xi in zip(w, x))
    if not sxx > 0:
        return None
    slope = sum(wi * (xi - mx) * (yi - my) for wi, xi, yi in zip(w, x, y)) / sxx
    chi2 = sum(wi * (yi - my - slope * (xi - mx)) ** 2 for wi, xi, yi in zip(w, x, y))
    scale = max(1.0, chi2 / (len(x) - 2))

    def predict(at):
        d = at - mx
        return my + slope * d, math.sqrt(scale * (1.0 / sw + d * d / sxx))
    return slope, math.sqrt(scale / sxx), predict


def power_law_fit(points):
    """weighted_line of ln(1/tau) on ln(Gamma): points (Gamma, tau, s.e.), ln(tau)'s errors
    se/tau. Returns (slope, its s.e., predict) or None (as weighted_line, or a tau not
    positive); predict(Gamma) gives (1/tau, its s.e.) on the line."""
    if any(t is None or not t > 0 for _, t, _ in points):
        return None
    fit = weighted_line([math.log(g) for g, _, _ in points], [-math.log(t) for _, t, _ in points],
                        [None if e is None else e / t for _, t, e in points])
    if fit is None:
        return None
    slope, slope_se, line = fit

    def predict(gamma):
        y, ye = line(math.log(gamma))
        return math.exp(y), math.exp(y) * ye
    return slope, slope_se, predict


def rule_trend(points, sign, what="y", against="x"):
    """ "y grows (sign +1) / falls (sign -1) with x": points (x, y, s.e.); the weighted_line's
    slope has that sign beyond 3 s.e. (agrees), the other sign beyond 3 s.e. (differs), else not
    resolved; so is a set of points weighted_line cannot fit. Returns (verdict, rule, slope,
    slope s.e.)."""
    rule = (f"slope of {what} against {against} (weighted fit, all points) {'above' if sign > 0 else 'below'} 0 "
            f"by {K_SIGNIFICANT:g} s.e.")
    fit = weighted_line([p[0] for p in points], [p[1] for p in points], [p[2] for p in points])
    if fit is None:
        return UNRESOLVED, rule, None, None
    slope, se = fit[0], fit[1]
    if sign * slope > K_SIGNIFICANT * se:
        return AGREES, rule, slope, se
    if -sign * slope > K_SIGNIFICANT * se:
        return DIFFERS, rule, slope, se
    return UNRESOLVED, rule, slope, se


def rule_rate_linear_then_saturating(points):
    """ "1/tau about linear in Gamma at low Gamma, then saturating": points (Gamma, tau, s.e.;
    the s.e. None where a seed is censored or only one seed has a tau). Two parts, combined:
    "linear", the slope of ln(1/tau) against ln(Gamma) over the drives below LOW_GAMMA (at least
    three, each with an error) by rule_interval inside LINEAR_SLOPE; "saturates", 1/tau at the
    largest Gamma below that line extended, by rule_exceeds (agrees: below by more than 3
    combined s.e.; differs: above by as much; a rate that keeps to the line is not resolved).
    Returns (verdict, rule, parts): parts holds "slope" and "slope_se" (None without a fit),
    "linear" and "saturates" (verdicts), "why" ({part: reason} for each part not agreeing), and
    "top" (the largest Gamma) with "rate" and "line" there, each (value, s.e.), when they exist."""
    rule = (f"slope of ln(1/tau) vs ln Γ over the drives below Γ = {LOW_GAMMA:g} (at least three) ± {K_INTERVAL:g} "
            f"s.e. inside [{LINEAR_SLOPE[0]:g}, {LINEAR_SLOPE[1]:g}], and 1/tau at the largest Γ below that line by "
            f"more than {K_SIGNIFICANT:g} combined s.e.")
    parts = {"slope": None, "slope_se": None, "linear": UNRESOLVED, "saturates": UNRESOLVED, "why": {}}
    low = [p for p in points if p[0] < LOW_GAMMA]
    fit = power_law_fit(low)
    if fit is None:
        parts["why"]["linear"] = (f"no slope: {len(low)} drives below Γ = {LOW_GAMMA:g}" if len(low) < 3 else
                                  f"no slope: a drive below Γ = {LOW_GAMMA:g} without a tau error")
        parts["why"]["saturates"] = "no low-Γ line to compare with"
        return UNRESOLVED, rule, parts
    parts["slope"], parts["slope_se"], predict = fit
    parts["linear"] = rule_interval(parts["slope"], parts["slope_se"], *LINEAR_SLOPE)[0]
    if parts["linear"] == DIFFERS:
        parts["why"]["linear"] = ("the low-Γ slope below" if parts["slope"] < LINEAR_SLOPE[0] else
                                  "the low-Γ slope above") + " the range of 'about linear'"
    elif parts["linear"] == UNRESOLVED:
        parts["why"]["linear"] = "the low-Γ slope within errors of a bound of its range"
    top = max(points)
    if top[0] < LOW_GAMMA:
        parts["why"]["saturates"] = f"no drive at or above Γ = {LOW_GAMMA:g}"
        return combine([parts["linear"], parts["saturates"]]), rule, parts
    parts["top"] = top[0]
    if top[2] is None:
        parts["why"]["saturates"] = f"tau at Γ = {top[0]:.2g} without an error"
    else:
        parts["line"] = predict(top[0])
        parts["rate"] = (1.0 / top[1], top[2] / top[1] ** 2)
        parts["saturates"] = rule_exceeds(*parts["line"], *parts["rate"])[0]
        if parts["saturates"] != AGREES:
            parts["why"]["saturates"] = f"1/tau at Γ = {top[0]:.2g} " + (
                "above the low-Γ line" if parts["saturates"] == DIFFERS else "within errors of the low-Γ line")
    return combine([parts["linear"], parts["saturates"]]), rule, parts


def rule_onset(quiet, segregated, lo, hi):
    """The onset of segregation: quiet (not segregated) and segregated N; the onset lies between
    the largest quiet N below the smallest segregated one and that one. agrees when that
    bracket lies inside [lo, hi]; differs when it lies wholly outside; not resolved otherwise
    (no segregated N, or a bracket wider than the range)."""
    rule = f"onset bracket inside [{lo:g}, {hi:g}]"
    if not segregated:
        return (DIFFERS if quiet and max(quiet) > hi else UNRESOLVED), rule
    top = min(segregated)
    below = [n for n in quiet if n < top]
    bottom = max(below) if below else None
    if bottom is not None and lo <= bottom and top <= hi:
        return AGREES, rule
    if top < lo or (bottom is not None and bottom > hi):
        return DIFFERS, rule
    return UNRESOLVED, rule


def onset_bracket(points):
    """(bottom, top) of the DEM's onset from (N, flag) pairs: the smallest segregated N and the
    largest not segregated N below it (None where there is none)."""
    seg = [n for n, f in points if f == "segregated"]
    top = min(seg) if seg else None
    quiet = [n for n, f in points if f == "not segregated" and (top is None or n < top)]
    return (max(quiet) if quiet else None), top


def in_transition(n, bracket):
    """An N strictly inside the onset bracket (above its last quiet N, below its first
    segregated one): where the DEM's runs may be too slow to decide (critical slowing near N_c)
    without contradicting the bracket. Without a quiet and a segregated N there is no bracket."""
    bottom, top = bracket
    return top is not None and bottom is not None and bottom < n < top


def rule_zero_nonzero_zero(flags):
    """ "zero at low x, nonzero at intermediate, zero again at high": flags per x in order,
    each "segregated", "not segregated" or "not resolved". Any not resolved: not resolved;
    else agrees when the first and last are not segregated and one in between is."""
    rule = "not segregated at the lowest and highest Γ, segregated in between; every Γ resolved"
    if len(flags) < 3 or any(f == UNRESOLVED for f in flags):
        return UNRESOLVED, rule
    ok = flags[0] == "not segregated" and flags[-1] == "not segregated" and "segregated" in flags[1:-1]
    return (AGREES if ok else DIFFERS), rule


def rule_needs_near(flags):
    """ "segregation needs the window near the driven piston": flags per window position from
    the nearest to the farthest, each "segregated", "not segregated" or "not resolved". agrees
    when the nearest is segregated and the farthest is not; differs when the nearest is not
    segregated or the farthest is; any not resolved: not resolved."""
    rule = "segregated at the window nearest the driven piston, not segregated at the farthest; every position resolved"
    if len(flags) < 2 or any(f == UNRESOLVED for f in flags):
        return UNRESOLVED, rule
    ok = flags[0] == "segregated" and flags[-1] == "not segregated"
    return (AGREES if ok else DIFFERS), rule


class Evidence:
    """What the seeds of one point can support: counts of the verdicts of its runs."""

    def __init__(self, runs, segregated=0, not_segregated=0, not_resolved=0, still_changing=0, duration=None,
                 reason=""):
        self.runs, self.segregated, self.not_segregated = runs, segregated, not_segregated
        self.not_resolved, self.still_changing, self.duration, self.reason = not_resolved, still_changing, duration, reason

    def unresolved_because(self, single_seed_ok=False):
        """Empty when the point can carry a verdict about eps; otherwise what it would take."""
        if self.runs == 0:
            return "no finished runs"
        if self.not_resolved:
            return f"{self.not_resolved} of {self.runs} runs too short to tell ({self.reason})"
        if self.still_changing:
            d = f" (longer than {self.duration:.3g} s)" if self.duration else ""
            return f"eps still changing at the end in {self.still_changing} of {self.runs} runs: run longer{d}"
        if self.runs < MIN_SEEDS and not single_seed_ok:
            return f"a single seed: the scatter over seeds is the error; run {MIN_SEEDS + 1} or more seeds"
        return ""

    def flag(self):
        """The point's verdict for a pattern rule: segregated / not segregated when all its runs
        agree and it is resolved, else not resolved."""
        if self.unresolved_because():
            return UNRESOLVED
        if self.segregated == self.runs:
            return "segregated"
        if self.not_segregated == self.runs:
            return "not segregated"
        return UNRESOLVED


def combine(verdicts):
    """Several rules together: differs if any differs, agrees if all agree, else not resolved."""
    if any(v == DIFFERS for v in verdicts):
        return DIFFERS
    if verdicts and all(v == AGREES for v in verdicts):
        return AGREES
    return UNRESOLVED


DEVELOPMENT_LEVEL = 0.2  # the level of |eps_1| whose first time the sensitivity compares


def seed_mean(values):
    """(mean, standard error over seeds or None with fewer than 2, count) of the values that
    exist (None: that run has none)."""
    v = [x for x in values if x is not None]
    if not v:
        return None, None, 0
    m = sum(v) / len(v)
    se = math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1) / len(v)) if len(v) >= 2 else None
    return m, se, len(v)


def sensitivity_variant(summaries):
    """One sensitivity variant from its runs' summary.json: eps_raw and the time |eps_1| first
    reaches DEVELOPMENT_LEVEL (summary segregation.development), each as seed_mean."""
    def reached(seg):
        return next((d["time"] for d in seg.get("development", []) if d["level"] == DEVELOPMENT_LEVEL), None)
    segs = [s["segregation"] for s in summaries]
    return {"runs": len(segs),
            "segregated": sum(1 for g in segs if g.get("verdict") == "segregated"),
            "eps_raw": seed_mean([g.get("eps_raw") for g in segs]),
            "t_dev": seed_mean([reached(g) for g in segs])}


def sensitivity_shifts(base, variant):
    """[(quantity, variant - base, combined s.e., shifted)] for eps_raw and the development
    time; shifted is True beyond K_SIGNIFICANT combined standard errors, False within, None
    when an error is missing."""
    out = []
    for name, key in (("eps_raw", "eps_raw"), ("time to the level", "t_dev")):
        (a, ea, _), (b, eb, _) = base[key], variant[key]
        if a is None or b is None:
            out.append((name, None, None, None))
            continue
        e = math.hypot(ea, eb) if ea is not None and eb is not None else None
        out.append((name, b - a, e, None if e is None else abs(b - a) > K_SIGNIFICANT * e))
    return out


ESCAPE_LEVEL = 0.1  # [|eps_1|] the level whose first time splits tau into escape and growth


def tau_split(summaries):
    """tau of each segregated run split at the first time |eps_1| reaches ESCAPE_LEVEL (summary
    segregation.development): (escape, growth) = (that time, tau - that time), each as seed_mean
    over the runs that have both (a run whose tau comes before the level has no split)."""
    esc, grow = [], []
    for s in summaries:
        seg = s.get("segregation", {})
        t = next((d["time"] for d in seg.get("development", []) if d["level"] == ESCAPE_LEVEL), None)
        if seg.get("tau") is None or t is None or t > seg["tau"]:
            continue
        esc.append(t)
        grow.append(seg["tau"] - t)
    return seed_mean(esc), seed_mean(grow)


def gamma_axis(ax, gammas):
    """A logarithmic Γ axis ticked at the drives run, in plain numbers."""
    ax.set_xscale("log")
    ax.xaxis.set_major_locator(matplotlib.ticker.FixedLocator(gammas))
    ax.xaxis.set_major_formatter(matplotlib.ticker.FuncFormatter(lambda v, _: f"{v:.2g}"))
    ax.xaxis.set_minor_locator(matplotlib.ticker.NullLocator())
    ax.set_xlabel("Γ")


def save(fig, root, name):
    os.makedirs(os.path.join(root, "figures"), exist_ok=True)
    path = os.path.join(root, "figures", name)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return os.path.join("figures", name)


def log_linear_fit(fraction, width):
    """The least-squares line through ln(fraction) against x [mm] over the non-empty slabs but
    the last (the piston's stroke): (slope [1/mm], R², slabs used), or None with fewer than 3."""
    used = [(i, m) for i, m in enumerate(fraction[:-1]) if m > 0]  # an empty slab has no logarithm
    if len(used) < 3:
        return None
    slope, _, r2 = linear_fit([(i + 0.5) * width * 1e3 for i, _ in used], [math.log(m) for _, m in used])
    return slope, r2, len(used)


def linear_fit(x, y):
    n = len(x)
    mx, my = sum(x) / n, sum(y) / n
    sxx = sum((a - mx) ** 2 for a in x)
    sxy = sum((a - mx) * (b - my) for a, b in zip(x, y))
    slope = sxy / sxx
    ss_res = sum((b - (my + slope * (a - mx))) ** 2 for a, b in zip(x, y))
    ss_tot = sum((b - my) ** 2 for b in y)
    return slope, my - slope * mx, 1.0 - ss_res / ss_tot if ss_tot > 0 else 1.0


# The studies each figure's rows read (name prefixes, as Report.study looks them up): a row is
# interim while one of them has runs missing from its tables.
FIGURE_STUDIES = {"Fig. 4": ("fig4",), "Fig. 6a": ("fig6",), "Fig. 6b": ("fig6", "fig9"), "Fig. 7-8": ("fig8",),
                  "Fig. 9": ("fig9",), "Fig. 9 (granseg)": ("fig6", "fig9"), "Fig. 10": ("fig10_",),
                  "Fig. 10 (granseg)": ("fig10_",),
                  "Fig. 10 (granseg, v0 ∝ f)": ("fig10_", "fig10v"), "Fig. 10b": ("fig10b",), "Fig. 11": ("fig11",),
                  "Fig. 12": ("fig11", "fig12"), "Fig. 10b (near)": ("gravity_window",),
                  "Fig. 12 (near)": ("gravity_window",), "Sensitivity": ("sensitivity",)}


def study_completeness(root, manifest):
    """{study name: (runs in its results.csv, runs the study has)} for the manifest's studies."""
    out = {}
    for s in manifest["studies"]:
        path = os.path.join(root, s["name"], "results.csv")
        out[s["name"]] = (len(read_rows(path)) if os.path.exists(path) else 0, int(s.get("runs", 0)))
    return out


def interim_mark(figure, completeness, word="interim"):
    """The verdict's note for a row whose studies miss runs ("" when none does): 'interim: <study>
    k of n runs' (word: "interim" for `reproduce --interim`, else "runs missing": failed runs)."""
    missing = [(name, done, total) for name, (done, total) in completeness.items()
               if done < total and any(name.startswith(p) for p in FIGURE_STUDIES.get(figure, ()))]
    if not missing:
        return ""
    return f"{word}: " + ", ".join(f"{name} {done} of {total} runs" for name, done, total in missing)


def verdict_cell(verdict, figure, report):
    """The report's verdict cell: bold, with the interim note of the report's tables."""
    word = "interim" if report.manifest.get("interim") else "runs missing"
    mark = interim_mark(figure, report.completeness, word) if verdict != NOT_RUN else ""
    return f"**{verdict}** ({mark})" if mark else f"**{verdict}**"


class Report:
    def __init__(self, root):
        self.root = root
        with open(os.path.join(root, "reproduce.json")) as f:
            self.manifest = json.load(f)
        self.quick = self.manifest["mode"] == "quick"
        self.rows, self.figures, self.notes = [], [], []
        self.calibrated = None  # another Report, whose rows go beside these (--calibrated)
        self.completeness = study_completeness(root, self.manifest)

    def result(self, figure, claim, measured, verdict, reason="", rule=""):
        self.rows.append((figure, claim, measured, rule, verdict, reason))

    def not_run(self, claims):
        for c in claims:
            self.result(*c, "–", NOT_RUN)

    def study(self, prefix):
        for s in self.manifest["studies"]:
            if s["name"].startswith(prefix):
                st = Study(self.root, s["name"])
                return st if st.ok else None
        return None

    # -----------------------------------------------------------------------------------------
    def fig4(self):
        claims = [("Fig. 4", "N = 500: near-uniform profile"),
                  ("Fig. 4", "N >= 1000: near-exponential along x, denser at the cool end"),
                  ("Fig. 4", "N = 2000: about 40 % of the particles in the 5 % of the volume at the cool end")]
        st = self.study("fig4")
        if not st:
            self.not_run(claims)
            return
        profiles = {}
        for p in st.points:
            runs = st.runs.get(p["point"], [])
            if not runs:
                continue
            fr = [r["summary"]["profile"]["fraction"] for r in runs]
            k = len(fr)
            slabs = [seed_mean([f[i] for f in fr]) for i in range(len(fr[0]))]
            mean = [m for m, _, _ in slabs]
            err = [e for _, e, _ in slabs] if k >= 2 else runs[0]["summary"]["profile"]["fraction_stderr"]
            width = runs[0]["summary"]["profile"]["slab_width"]
            profiles[int(st.value(p["point"], "particles.count"))] = (mean, err, width, k, fr)
        fig, ax = plt.subplots(figsize=(6, 4.5))
        for c, n in enumerate(sorted(profiles)):
            mean, err, width, k, _ = profiles[n]
            x = [(i + 0.5) * width * 1e3 for i in range(len(mean))]
            ax.errorbar(x, mean, yerr=err, marker="o", ms=3, capsize=2, color=COLORS[c % len(COLORS)], label=f"N = {n}")
        ax.set_yscale("log")
        any_run = next((r[0] for r in st.runs.values() if r), None)
        length = any_run["summary"].get("geometry", {}).get("length") if any_run else None
        ax.set_xlabel(f"x [mm] (cool end at 0, piston at {1e3 * length:.0f})" if length else "x [mm] (cool end at 0)")
        ax.set_ylabel("fraction of particles per slab")
        ax.set_title(f"Density profiles, single cell, {conditions(st)} (Fig. 4)")
        ax.legend()
        fig.tight_layout()
        self.figures.append(("Fig. 4: density profiles", save(fig, self.root, "fig4_profiles.png")))

        # The last slab holds the piston's stroke; the comparisons use the slabs before it.
        counts = sorted(profiles)
        low = counts[0] if counts else None
        if low is not None:
            mean, err, _, _, _ = profiles[low]
            last = len(mean) - 2
            v, rule = rule_near_uniform(mean[0], err[0], mean[last], err[last])
            r, er = ratio_with_error(mean[0], err[0], mean[last], err[last])
            uniform = 1.0 / len(mean)
            text = (f"N = {low}: cool-end slab {fmt(mean[0], err[0])} (uniform: {uniform:.3g}); first/slab-{last + 1} "
                    f"ratio {fmt(r, er) if r is not None else 'unbounded (empty slab)'}")
            self.result(*claims[0], text, v, "" if v == AGREES else
                        ("already denser at the cool end at this N" if v == DIFFERS else "ratio within errors of the bound"),
                        rule + f"; the study's smallest N ({low})")
        else:
            self.result(*claims[0], "–", NOT_RUN)
        fits = []
        for n in counts:
            if n < 1000:
                continue
            mean, _, width, k, fr = profiles[n]
            fit = log_linear_fit(mean, width)
            if fit is None:
                continue
            per_seed = [log_linear_fit(f, width) for f in fr]
            r2, r2_se, _ = seed_mean([q[1] for q in per_seed if q is not None])
            falls = all(q is not None and q[0] < 0 for q in per_seed)
            v = (DIFFERS if not falls else
                 rule_interval(r2, r2_se, EXPONENTIAL_R2, 1.0)[0] if r2_se is not None else UNRESOLVED)
            fits.append({"n": n, "length": -1.0 / fit[0] if fit[0] < 0 else None, "r2": r2, "r2_se": r2_se, "slabs": fit[2],
                         "seeds": k, "verdict": v})
        if fits:
            text = "; ".join(f"N = {q['n']}: decay length {fmt(q['length'])} mm (mean profile), R² {fmt(q['r2'], q['r2_se'])} "
                             f"over {q['seeds']} seeds ({q['slabs']} slabs)" for q in fits)
            v = combine([q["verdict"] for q in fits])
            reasons = []
            for q in fits:
                if q["verdict"] == DIFFERS:
                    reasons.append(f"N = {q['n']}: not exponential over the whole cell (a dense cluster at the cool end "
                                   "and a gas beyond it)")
                elif q["verdict"] == UNRESOLVED:
                    seeds = seeds_to_place(q["r2"], q["r2_se"], q["seeds"], (EXPONENTIAL_R2,))
                    reasons.append(f"N = {q['n']}: R² within errors of {EXPONENTIAL_R2:g}"
                                   + (f" (about {seeds} seeds would place it)" if seeds else ""))
            self.result(*claims[1], text, v, "; ".join(reasons),
                        "least-squares line through ln(fraction) vs x over the non-empty slabs but the piston's, fitted "
                        f"per seed: slope < 0 in every seed and R² (mean over seeds) ± {K_INTERVAL:g} s.e. inside "
                        f"[{EXPONENTIAL_R2:.2f}, 1] at every N ≥ 1000")
        else:
            self.result(*claims[1], "–", NOT_RUN)
        if 2000 in profiles:
            mean, err, width, _, _ = profiles[2000]
            v, rule = rule_interval(mean[0], err[0], 0.30, 0.50, "cool-end slab fraction")
            self.result(*claims[2], f"{100 * mean[0]:.1f} ± {100 * err[0]:.1f} % in the cool-end slab "
                        f"({100 / len(mean):.0f} % of the length)", v,
                        "" if v == AGREES else "the cluster is more (or less) compact than the paper's; contact stiffness and restitution are granseg's choices",
                        rule + " (about 40 %: ± 10 %)")
        else:
            self.result(*claims[2], "–", NOT_RUN)

    # -----------------------------------------------------------------------------------------
    def fig6(self):
        claims = [("Fig. 6a", "F(N) is non-monotonic"),
                  ("Fig. 6a", "F is slightly larger for windows farther from the driven piston")]
        st = self.study("fig6")
        flux_path = os.path.join(st.dir, "flux.csv") if st else None
        if not st or not os.path.exists(flux_path):
            self.not_run(claims)
            return None
        rows = read_rows(flux_path)
        windows = {}
        for r in rows:
            windows.setdefault(r["window"], []).append((float(r["N"]), float(r["rate"]), float(r["rate_stderr"])))
        model_dir = os.path.join(st.dir, "model")
        fig, ax = plt.subplots(figsize=(6.5, 4.5))
        for c, (w, pts) in enumerate(sorted(windows.items(), key=lambda kv: window_center(kv[0]))):
            pts.sort()
            ax.errorbar([p[0] for p in pts], [p[1] for p in pts], yerr=[p[2] for p in pts], marker="o", ms=3, capsize=2,
                        color=COLORS[c % len(COLORS)], label=f"window {w}")
        curve = os.path.join(model_dir, "flux_function.csv")
        if os.path.exists(curve):
            cc = read_columns(curve)
            ax.plot(cc["N"], cc["F"] if "F" in cc else cc[list(cc.keys())[1]], color="0.3", lw=1,
                    label="smoothed F the model uses")
        ax.set_xlabel("N (particles in the cell)")
        ax.set_ylabel("F(N): wall collisions in the window [1/s]")
        ax.set_title(f"Flux function, single cell, {conditions(st)} (Fig. 6a)")
        ax.legend(fontsize="small")
        fig.tight_layout()
        self.figures.append(("Fig. 6a: flux function", save(fig, self.root, "fig6a_flux.png")))

        model_window = study_model_window(st.dir)
        per_window = []
        for w, pts in sorted(windows.items(), key=lambda kv: window_center(kv[0])):
            k = max(range(len(pts)), key=lambda i: pts[i][1])
            v, rule = rule_non_monotonic(pts)
            per_window.append((w, pts[k], pts[-1], v))
        text = "; ".join(f"{w}: max {fmt(p[1], p[2])} /s at N = {p[0]:.0f}, {fmt(l[1], l[2])} at N = {l[0]:.0f} ({v})"
                         for w, p, l, v in per_window)
        chosen = [v for w, _, _, v in per_window if w == model_window] or [v for *_, v in per_window]
        verdict = combine(chosen)
        self.result(*claims[0], text, verdict,
                    {AGREES: "", DIFFERS: "F rises up to the largest N measured",
                     UNRESOLVED: "the fall after the maximum is within the errors: measure larger N or more seeds"}[verdict],
                    rule_non_monotonic([])[1] + (f"; verdict from the flux model's window {model_window}" if model_window
                                                 else "; every window"))
        peaks = [(window_center(w), p[1], p[2]) for w, p, _, _ in per_window]
        if len(peaks) >= 2:
            # Farther from the driven piston = smaller x (the piston is at x = L).
            ordered = [rule_exceeds(b_[1], b_[2], a_[1], a_[2])[0] != AGREES for a_, b_ in zip(peaks, peaks[1:])]
            far, near = peaks[0], peaks[-1]
            r, er = ratio_with_error(far[1], far[2], near[1], near[2])
            v_ratio, rule = rule_interval(r, er, 1.0, 1.2, "farthest/nearest max-F ratio")
            v = v_ratio if all(ordered) else DIFFERS
            text = ", ".join(f"x = {c:.0f} mm: {fmt(v_, e)}" for c, v_, e in peaks) + f" (farthest/nearest ratio {fmt(r, er)})"
            self.result(*claims[1], text, v,
                        "" if v == AGREES else ("peak rates not ordered by window position" if not all(ordered) else
                                                "same direction, but the dependence is strong, not slight: the window nearer the piston sees a hotter, thinner gas"
                                                if v == DIFFERS else "ratio within errors of the bound"),
                        "max F does not rise significantly towards the piston (3 s.e.), and " + rule + " (slightly: up to 20 %)")
        else:
            self.result(*claims[1], "fewer than two windows", UNRESOLVED)
        return model_dir if os.path.exists(os.path.join(model_dir, "bifurcation.csv")) else None

    # -----------------------------------------------------------------------------------------
    def eps_panel(self, ax, st, points, label_of, title):
        for c, p in enumerate(points):
            runs = st.runs.get(p, [])
            if not runs:
                continue
            # The lowest seed finished (an interim report may lack seed 1).
            run = min(runs, key=lambda r: int(r["row"]["seed"]))
            t, e = series(run, "eps_1")
            if not t:
                continue
            ax.plot(t, running_mean(t, [abs(v) for v in e], 1.0), lw=0.8, color=COLORS[c % len(COLORS)],
                    label=f"{label_of(p)} (seed {run['row']['seed']})")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("$|\\varepsilon_1(t)|$ (1 s mean, one seed)")
        ax.set_ylim(0, 0.52)
        ax.set_title(title, fontsize="medium")
        ax.legend(fontsize="x-small")

    @staticmethod
    def model_eps_at(rows, n):
        """The model's largest stable eps at total n (nearest tabulated total of bifurcation.csv's rows)."""
        totals = sorted({float(r["total_N"]) for r in rows})
        nearest = min(totals, key=lambda t: abs(t - n))
        if abs(nearest - n) > 0.02 * n:
            return None
        stable = [float(r["eps"]) for r in rows if float(r["total_N"]) == nearest and r["stability"] == "stable"]
        return max(stable) if stable else None

    def fig9(self, model_dir):
        claims = [("Fig. 9", "no segregation up to about N = 1100, then eps grows towards 0.5 with N"),
                  ("Fig. 6b", "the flux model's steady eps agrees with the double-cell DEM")]
        st = self.study("fig9")
        if not st:
            self.not_run(claims)
            return
        pts = sorted((p["point"] for p in st.points), key=lambda p: st.value(p, "particles.count"))
        fig, (a, b, c) = plt.subplots(1, 3, figsize=(17, 4.5))
        self.eps_panel(a, st, pts, lambda p: f"N = {st.value(p, 'particles.count'):.0f}", "(a) $|\\varepsilon_1(t)|$")
        rows = []
        for p in pts:
            e, err, ev = st.eps(p)
            rows.append((st.value(p, "particles.count"), e, err, ev, st.stat(p, "eps_raw_mean"), st.stat(p, "eps_raw_stderr")))
        shown = [r for r in rows if r[1] is not None]
        b.errorbar([r[0] for r in shown], [r[1] for r in shown], yerr=[r[2] or 0.0 for r in shown], marker="o", capsize=3,
                   color=COLORS[0], label="DEM eps (resolved seeds; mean ± s.e.)")
        b.plot([r[0] for r in rows], [r[4] for r in rows], ls="none", marker="o", mfc="none", color=COLORS[0],
               label="DEM mean |eps_1| (every seed)")
        brow = read_rows(os.path.join(model_dir, "bifurcation.csv")) if model_dir else []
        if model_dir:
            for kind, color in (("stable", "0.2"), ("unstable", "0.65")):
                mp = sorted((float(r["total_N"]), float(r["eps"])) for r in brow if r["stability"] == kind)
                b.plot([q[0] for q in mp], [q[1] for q in mp], ls="none", marker=".", ms=2, color=color,
                       label=f"flux model, {kind}")
            b.set_xlim(min(r[0] for r in rows) - 100, max(r[0] for r in rows) + 100)
        b.set_xlabel("N")
        b.set_ylabel("steady $\\varepsilon$")
        b.set_ylim(-0.01, 0.52)
        b.set_title("(b) steady $\\varepsilon$ vs N", fontsize="medium")
        b.legend(fontsize="small")
        self.window_flux_panel(c, st, pts, model_dir)
        fig.suptitle(f"Double cell, {conditions(st)} (Fig. 9, 6b)")
        fig.tight_layout()
        self.figures.append(("Fig. 9 and 6b: eps versus N, DEM and flux model", save(fig, self.root, "fig9_eps_vs_N.png")))

        text = ", ".join(f"N = {n:.0f}: {eps_text(e, err, ev, raw, raw_err)}" for n, e, err, ev, raw, raw_err in rows)
        # An N the DEM cannot decide inside the onset bracket is the transition itself; anywhere
        # else it leaves the claim open.
        bracket = onset_bracket([(n, ev.flag()) for n, e, err, ev, *_ in rows])
        slow = [(n, ev.unresolved_because()) for n, e, err, ev, *_ in rows if ev.unresolved_because()]
        blocked = [(n, why) for n, why in slow if not in_transition(n, bracket)]
        transition = [n for n, _ in slow if in_transition(n, bracket)]
        v_onset, rule_on = rule_onset([n for n, e, err, ev, *_ in rows if ev.flag() == "not segregated"],
                                      [n for n, e, err, ev, *_ in rows if ev.flag() == "segregated"], 900, 1300)
        beyond = [(n, e, err) for n, e, err, ev, *_ in rows if ev.flag() == "segregated"]
        v_grow, rule_gr = rule_grows(beyond)
        rule9 = (rule_on + " (about 1100: ± 200) and " + rule_gr + "; every N resolved but those inside the onset bracket "
                 "(between its last quiet and first segregated N)")
        left = (f"not resolved inside the onset bracket, so left to it: N = {', '.join(f'{n:.0f}' for n in transition)}"
                if transition else "")
        if blocked:
            self.result(*claims[0], text, UNRESOLVED, "; ".join(f"N = {n:.0f}: {why}" for n, why in blocked), rule9)
        else:
            v9 = combine([v_onset, v_grow])
            why = ("" if v9 == AGREES else
                   "onset away from the paper's ~1100" if v_onset == DIFFERS else
                   "eps falls with N beyond the onset" if v_grow == DIFFERS else "onset or growth within the errors")
            self.result(*claims[0], text, v9, "; ".join(x for x in (why, left) if x), rule9)
        if model_dir:
            with open(os.path.join(model_dir, "summary.json")) as f:
                msum = json.load(f)
            nc, nc_err = msum.get("critical_total_N"), msum.get("critical_total_N_stderr")
            unc_path = os.path.join(model_dir, "bifurcation_uncertainty.csv")
            unc = read_rows(unc_path) if os.path.exists(unc_path) else []
            diffs = []
            for n, e, err, ev, *_ in rows:
                m = self.model_eps_at(brow, n)
                if m is None:
                    continue
                m_err = nearest_number(unc, "total_N", n, "eps_stable_stderr")
                diffs.append((n, m, m_err, e, err, ev))
            text = f"model N_c = {fmt(nc, nc_err)}; " + ", ".join(
                f"N = {n:.0f}: model {fmt(m, me)}, DEM {fmt(e, err)}" for n, m, me, e, err, _ in diffs)
            rule = ("model - DEM eps " + rule_interval(0, 0, -0.05, 0.05)[1].split(" ", 1)[1]
                    + " at every N (tolerance 0.05) where the DEM is resolved; an N it cannot decide is left out only "
                    "inside its onset bracket (Fig. 9), and 2 or more N are compared")
            slow = [(n, ev.unresolved_because()) for n, m, me, e, err, ev in diffs if ev.unresolved_because()]
            blocked = [(n, why) for n, why in slow if not in_transition(n, bracket)]
            compared = [d for d in diffs if not d[5].unresolved_because()]
            left = ("the DEM not resolved inside its onset bracket, so not compared: N = "
                    + ", ".join(f"{n:.0f}" for n, _ in slow if in_transition(n, bracket))) if len(slow) > len(blocked) else ""
            if not diffs:
                self.result(*claims[1], text, NOT_RUN, "the model's table does not reach these N", rule)
            elif blocked or len(compared) < 2:
                self.result(*claims[1], text, UNRESOLVED,
                            "; ".join(f"DEM N = {n:.0f}: {why}" for n, why in blocked) or
                            f"only {len(compared)} N both in the model's table and resolved in the DEM", rule)
            else:
                verdicts = [rule_interval(m - e, math.hypot(me or 0.0, err or 0.0) if err is not None else None,
                                          -0.05, 0.05)[0] for n, m, me, e, err, _ in compared]
                v = combine(verdicts)
                # The mixing explains a model ahead of the DEM (its eps higher), not one behind it.
                ahead = all(m - e > 0 for (n, m, me, e, err, _), vd in zip(compared, verdicts) if vd == DIFFERS)
                why = ("" if v == AGREES else
                       (MODEL_PREMISE_REASON if ahead else "the model's eps lies below the DEM's at some N where they "
                                                             "differ, which the window's mixing (docs/model.md) does not explain")
                       if v == DIFFERS else "the difference is within the errors of the tolerance")
                self.result(*claims[1], text, v, "; ".join(x for x in (why, left) if x), rule)
        else:
            self.result(*claims[1], "–", NOT_RUN, "no flux model (Fig. 6 study)")
        self.relaxation_row(st, pts, model_dir)

    @staticmethod
    def even_state_rows(st, pts):
        """Per N, even_state_relaxation of its runs resolved as not segregated: ([(N, [fits])]
        for the N with two or more, [N with just one]); an N without any is not the even state's."""
        rows, short = [], []
        for p in pts:
            runs = st.runs.get(p, [])
            fits = [f for f in (even_state_relaxation(r) for r in runs
                                if r["summary"].get("segregation", {}).get("verdict") == "not segregated") if f]
            if len(fits) >= 2:
                rows.append((st.value(p, "particles.count"), fits))
            elif fits:
                short.append(st.value(p, "particles.count"))
        return rows, short

    def relaxation_row(self, st, pts, model_dir):
        """granseg's reading of Fig. 9 from the even side: the even state's relaxation rate
        against N and the N where a line through it reaches 0 (critical slowing), and the level of
        the window flux against the single cell's F(N/2) (the flux model's input)."""
        rows, short = self.even_state_rows(st, pts)
        if not rows:
            return
        fin_path = os.path.join(model_dir, "flux_input.csv") if model_dir else ""
        fin = read_rows(fin_path) if os.path.exists(fin_path) else []
        parts = []
        for n, fits in rows:
            rate = seed_mean([f["rate"] for f in fits])
            fd = seed_mean([f["rate_fd"] for f in fits])
            level = seed_mean([f["level"] for f in fits])
            text = (f"N = {n:.0f} ({len(fits)} runs): rate {fmt(rate[0], rate[1], 2)} /s (fluctuation-dissipation "
                    f"{fmt(fd[0], fd[1], 2)}), F = {fmt(level[0], level[1])} /s")
            single = table_at(fin, n / 2)
            if single is not None and single[0] > 0:
                ratio = level[0] / single[0]
                ratio_se = ratio * math.hypot((level[1] or 0.0) / level[0], single[1] / single[0])
                text += f" ({fmt(ratio, ratio_se, 3)} of the single cell's F({n / 2:.0f}) = {fmt(*single)})"
            parts.append(text)
        text = "; ".join(parts)
        line = zero_crossing([(n, f["rate"]) for n, fits in rows for f in fits])
        if line is None:
            text += "; no line to 0: fewer than 3 N, or the rate does not fall with N significantly"
        else:
            text += (f"; a line through the runs' rates (slope {fmt(line[2], line[3], 2)} /s per particle) reaches 0 "
                     f"at N = {fmt(line[0], line[1])}")
        if short:
            text += "; a single even run, left out: N = " + ", ".join(f"{n:.0f}" for n in short)
        self.result("Fig. 9 (granseg)", "the even state's relaxation rate against N, where a line through it "
                    "reaches 0 (critical slowing), and its window flux against the single cell's F(N/2) "
                    "(not in the paper)", text, INFO, "",
                    "reported, no claim to test: per N, means over the runs resolved as not segregated ± s.e. over "
                    "them (2-3 runs: the errors themselves uncertain by 40-70 %); rate: the least-squares drift of "
                    "N_1 - N/2 towards 0 over the steady interval (2 F'(N/2) in Eq. 10; positive in any even run, "
                    "so its size and trend are the information, not its sign), fluctuation-dissipation F / var "
                    "(lower where crossings come in bursts); the line: least squares over the runs, drawn when "
                    "its slope is negative beyond Student's t at 3 sigma, its zero's s.e. by the delta method, a "
                    "linear fall near N_c being the mean-field expectation; F: the window's crossings out of a "
                    "compartment per second; the single cell's F(N/2) linear between its table's counts")

    def window_flux_panel(self, ax, st, pts, model_dir):
        """The double cell's own window flux against the count it leaves (window_rate_samples of
        every run in 1 s spans, binned; the spans' s.e. a little low where crossings come in bursts
        over several seconds), beside the single cell's F(N) that feeds the model."""
        width, group = 20.0, 20  # particles per bin; row intervals (0.05 s) per span: 1 s
        for c, p in enumerate(pts):
            bins = {}
            for r in st.runs.get(p, []):
                for n, rate in window_rate_samples(r, group) or []:
                    bins.setdefault(math.floor(n / width), []).append(rate)
            shown = sorted((k, v) for k, v in bins.items() if len(v) >= 20)
            if not shown:
                continue
            ax.errorbar([(k + 0.5) * width for k, _ in shown], [statistics.fmean(v) for _, v in shown],
                        yerr=[statistics.stdev(v) / math.sqrt(len(v)) for _, v in shown], ls="none", marker=".",
                        ms=3, lw=0.6, color=COLORS[c % len(COLORS)],
                        label=f"double cell, N = {st.value(p, 'particles.count'):.0f}")
        table = os.path.join(model_dir, "flux_input.csv") if model_dir else ""
        if os.path.exists(table):
            rows = read_rows(table)
            ax.errorbar([float(r["N"]) for r in rows], [float(r["rate"]) for r in rows],
                        yerr=[float(r["rate_stderr"] or 0.0) for r in rows], ls="none", marker="s", ms=3,
                        capsize=2, color="k", label="single cell F(N) (the model's input)")
        line = os.path.join(model_dir, "flux_function.csv") if model_dir else ""
        if os.path.exists(line):
            rows = read_rows(line)
            ax.plot([float(r["N"]) for r in rows], [float(r["F"]) for r in rows], lw=0.8, color="0.5",
                    label="its interpolant")
        ax.set_xlabel("particles in the compartment n")
        ax.set_ylabel("window flux out of it [1/s]")
        # Within one even run the points rise with n whatever F is: a count above N/2 is one on its
        # way back (even_state_relaxation). Across runs and N the level is the information.
        ax.set_title("(c) window flux vs count (steady intervals, 1 s spans, 20-particle bins ± s.e.;\n"
                     "within a run the rise is the count's own relaxation, not F's shape)", fontsize="small")
        ax.legend(fontsize="x-small")

    # -----------------------------------------------------------------------------------------
    def fig8(self):
        claim = ("Fig. 7-8", "SJ-10 case: segregation appears after about 100 s, fully developed by about 200 s")
        st = self.study("fig8")
        if not st:
            self.result(*claim, "–", NOT_RUN)
            return
        runs = next(iter(st.runs.values()))
        fig, (a, b) = plt.subplots(1, 2, figsize=(12, 4.5))
        for c, r in enumerate(runs):
            t, e = series(r, "eps_1")
            a.plot(t, running_mean(t, [abs(v) for v in e], SLIDING), lw=1, color=COLORS[c % len(COLORS)],
                   label=f"seed {r['row']['seed']}")
            seg = r["summary"].get("segregation", {})
            if seg.get("tau") is not None and seg.get("eps") is not None:
                a.plot([seg["tau"]], [0.9 * seg["eps"]], marker="v", ms=7, color=COLORS[c % len(COLORS)], ls="none",
                       label="τ (90 % of the plateau)" if c == 0 else None)
        # The paper's times: its simulation "appears after about 100 s, fully developed by 200 s";
        # the flight's last snapshot, fully developed, at 176 s.
        for x, style, what in ((100, ":", "paper's simulation: appears (100 s), developed (200 s)"), (200, ":", None),
                               (176, "--", "flight: developed at 176 s")):
            a.axvline(x, ls=style, lw=1, color="0.45", label=what)
        a.set_xlabel("t [s]")
        a.set_ylabel(f"$|\\varepsilon_1|$ ({SLIDING:.0f} s mean)")
        a.set_ylim(0, 0.52)
        a.set_title("(a) segregation $|\\varepsilon_1(t)|$ (Fig. 7)", fontsize="medium")
        a.legend(fontsize="x-small", loc="upper right")
        first = min(runs, key=lambda r: int(r["row"]["seed"]))
        t, f12 = series(first, "flux_12")
        _, f21 = series(first, "flux_21")
        if t:
            b.plot(t, running_mean(t, f12, 10.0), lw=1, color="#d62728", label="1 → 2")
            b.plot(t, running_mean(t, f21, 10.0), lw=1, color="#1f77b4", label="2 → 1")
        b.set_xlabel("t [s]")
        b.set_ylabel("flux through the window [1/s] (10 s mean)")
        b.set_title(f"(b) window fluxes, seed {first['row']['seed']} (Fig. 8)", fontsize="medium")
        b.legend()
        fig.suptitle(f"SJ-10 case: N = {runs[0]['summary']['N']}, {conditions(st)}")
        fig.tight_layout()
        self.figures.append(("Fig. 7-8: SJ-10 case, segregation and window fluxes", save(fig, self.root, "fig8_sj10.png")))
        p = next(iter(st.runs))
        e, err, ev = st.eps(p)
        tau, tau_err, tau_bound = st.tau(p)
        text = (f"eps = {eps_text(e, err, ev, st.stat(p, 'eps_raw_mean'), st.stat(p, 'eps_raw_stderr'))}, tau = "
                + (fmt(tau, tau_err) + " s" if tau is not None else f"≥ {fmt(tau_bound)} s (censored)" if tau_bound else "–")
                + f" ({ev.segregated} of {ev.runs} runs segregated)")
        rule = rule_interval(0, 0, 100, 300, "tau (median over seeds)")[1] + " (about 100-200 s, with the paper's tolerance of its own reading)"
        why = ev.unresolved_because()
        if why:
            self.result(*claim, text, UNRESOLVED, why, rule)
        elif ev.flag() == "not segregated":
            self.result(*claim, text, DIFFERS, "no segregation within the run", rule)
        elif tau is None:
            v = DIFFERS if tau_bound is not None and tau_bound > 300 else UNRESOLVED
            self.result(*claim, text, v, "tau censored in more than half of the runs: run longer", rule)
        else:
            v, _ = rule_interval(tau, tau_err, 100, 300)
            why = "" if v == AGREES else "waiting time outside 100-300 s" if v == DIFFERS else "tau within errors of the bounds"
            runs_of_p = st.runs[p]
            seeds = seeds_to_place(tau, tau_err, len(runs_of_p), (100, 300)) if v == UNRESOLVED else None
            if seeds:
                hours = hours_per_run(runs_of_p)
                why += (f": the median's standard error falling as 1/sqrt(seeds), about {seeds} seeds would place it, "
                        f"about {seeds * hours:.0f} core-hours at this study's {hours:.2g} per run")
            self.result(*claim, text, v, why, rule)

    # -----------------------------------------------------------------------------------------
    def fig10(self):
        claims = [("Fig. 10", "zero g: eps does not depend on Gamma"),
                  ("Fig. 10", "zero g: 1/tau about linear in Gamma at low Gamma, saturating; tau ~ 100 s for Gamma < 1, never below ~10 s"),
                  ("Fig. 10b", "with gravity: eps zero at low Gamma, nonzero at intermediate Gamma, zero again at high Gamma")]
        st, stg, sv = self.study("fig10_"), self.study("fig10b"), self.study("fig10v")

        def gamma(s, p):
            return s.runs[p][0]["summary"]["drive"]["Gamma"]

        zero = sorted(st.runs, key=lambda p: gamma(st, p)) if st else []
        grav = sorted(stg.runs, key=lambda p: gamma(stg, p)) if stg else []
        scaled = sorted(sv.runs, key=lambda p: gamma(sv, p)) if sv else []
        speed = self.initial_speed_data(st, zero, sv, scaled, gamma)
        if not st and not stg:
            self.not_run(claims)
            self.initial_speed_row(speed)
            return
        fig, (a, b, c) = plt.subplots(1, 3, figsize=(15, 4.5))
        if st:
            self.eps_panel(a, st, zero, lambda p: f"Γ = {gamma(st, p):.2g}", "(a) zero g: $|\\varepsilon_1(t)|$")
        for s_, pts, color, label in ((st, zero, COLORS[0], "zero g"), (stg, grav, COLORS[1], "gravity"),
                                      (sv, scaled, COLORS[3], "zero g, initial speed ∝ f")):
            if not pts:
                continue
            g = [gamma(s_, p) for p in pts]
            e = [(gg,) + s_.eps(p) for gg, p in zip(g, pts)]
            e = [x for x in e if x[1] is not None]
            b.errorbar([x[0] for x in e], [x[1] for x in e], yerr=[x[2] or 0 for x in e], marker="o", capsize=3,
                       color=color, label=label)
            t = [s_.tau(p) for p in pts]
            tg = [(gg, 1.0 / tt[0], (tt[1] or 0) / tt[0] ** 2) for gg, tt in zip(g, t) if tt[0]]
            if tg:
                c.errorbar([x[0] for x in tg], [x[1] for x in tg], yerr=[x[2] for x in tg], marker="o", capsize=3,
                           color=color, label=label)
            # fig10v's fit is its row's (with fig10's shared drive, resolved drives only).
            fit = (power_law_fit([(gg, tt[0], tt[1]) for gg, tt in zip(g, t) if tt[0]]) if s_ is st else
                   speed["fits"]["tau"] if s_ is sv else None)
            if fit:
                g = [x[0] for x in speed["taus"]] if s_ is sv else g
                # The weighted fit; for fig10, the two slopes it is judged against, through the
                # lowest drive.
                lo, hi = min(g), max(g)
                grid = [lo * (hi / lo) ** (k / 40) for k in range(41)]
                c.plot(grid, [fit[2](x)[0] for x in grid], ls="--", color=color, lw=1,
                       label=f"weighted fit: $\\propto\\Gamma^{{{fit[0]:.2f} \\pm {fit[1]:.2f}}}$")
            if fit and s_ is st:
                anchor = tg[0]
                for slope, style, what in ((1.0, ":", "$\\propto\\Gamma$ (paper, low Γ)"),
                                          (0.5, "-.", "$\\propto\\Gamma^{0.5}$ (zero-g scaling)")):
                    c.plot(grid, [anchor[1] * (x / anchor[0]) ** slope for x in grid], ls=style, color="0.45", lw=1,
                           label=what)
        near = self.study("gravity_window")
        if near:
            x_near = max(near.value(p, "window.center") for p in near.runs)
            pn = sorted((p for p in near.runs if near.value(p, "window.center") == x_near), key=lambda p: gamma(near, p))
            en = [(gamma(near, p),) + near.eps(p) for p in pn]
            en = [x for x in en if x[1] is not None]
            if en:
                length = near.runs[pn[0]][0]["summary"]["geometry"]["length"]
                b.errorbar([x[0] for x in en], [x[1] for x in en], yerr=[x[2] or 0 for x in en], marker="s", capsize=3,
                           color=COLORS[2], label=f"gravity, window {1e3 * (length - x_near):.0f} mm from the piston")
        gammas = sorted({round(gamma(s_, p), 2) for s_, pts in ((st, zero), (stg, grav), (sv, scaled)) for p in pts})
        for ax in (b, c):
            gamma_axis(ax, gammas)
        b.set_ylabel("steady $\\varepsilon$")
        b.set_ylim(-0.01, 0.52)
        b.legend()
        b.set_title("(b) $\\varepsilon$ vs Γ", fontsize="medium")
        c.set_yscale("log")
        c.set_ylabel("1/τ [1/s]")
        c.legend(fontsize="small")
        c.set_title("(c) 1/τ vs Γ (segregated runs)", fontsize="medium")
        first = (st or stg).runs[next(iter((st or stg).runs))][0]["summary"]
        fig.suptitle(f"Double cell, N = {first['N']}, A = {1e3 * first['drive']['amplitude']:.3g} mm, f varied (Fig. 10)")
        fig.tight_layout()
        self.figures.append(("Fig. 10: eps and tau versus Gamma", save(fig, self.root, "fig10_gamma.png")))

        ze = [(gamma(st, p),) + st.eps(p) + (st.stat(p, "eps_raw_mean"), st.stat(p, "eps_raw_stderr")) for p in zero]
        text = ", ".join(f"Γ = {g:.2g}: {eps_text(e, err, ev, raw, re_)}" for g, e, err, ev, raw, re_ in ze)
        blocked = [(g, ev.unresolved_because()) for g, e, err, ev, *_ in ze if ev.unresolved_because()]
        v, rule = rule_independent([(e, err) for g, e, err, *_ in ze])
        rule += ", every Γ resolved"
        if not st:
            self.result(*claims[0], "–", NOT_RUN)
        elif blocked:
            self.result(*claims[0], text, UNRESOLVED, "; ".join(f"Γ = {g:.2g}: {why}" for g, why in blocked), rule)
        else:
            self.result(*claims[0], text, v, "" if v == AGREES else "eps varies with Gamma beyond its errors", rule)
        taus = [(gamma(st, p),) + st.tau(p) + (st.evidence(p),) for p in zero]
        shape_v, shape_rule, shape = rule_rate_linear_then_saturating(
            [(g, t, e) for g, t, e, *_ in taus if t is not None])
        rule = ("tau (median over seeds) ≥ 10 s at every Γ and inside [30, 300] s for Γ < 1 (± 2 s.e.); "
                + shape_rule)
        blocked = [(g, ev.unresolved_because() or ("tau censored: " + (f"≥ {fmt(b_)} s" if b_ else "no waiting time")))
                   for g, t, e, b_, ev in taus if ev.unresolved_because() or t is None]
        if not st:
            self.result(*claims[1], "–", NOT_RUN)
        elif blocked or len(taus) < 2:
            self.result(*claims[1], ", ".join(f"Γ = {g:.2g}: tau {fmt(t, e)}" for g, t, e, *_ in taus) or "–", UNRESOLVED,
                        "; ".join(f"Γ = {g:.2g}: {why}" for g, why in blocked) or "fewer than two Γ values", rule)
        else:
            text = ", ".join(f"Γ = {g:.2g}: tau {fmt(t, e)} s" for g, t, e, *_ in taus)
            every = power_law_fit([(g, t, e) for g, t, e, *_ in taus])
            if every is not None:
                text += f"; 1/tau ∝ Γ^{fmt(every[0], every[1], 2)} over every Γ"
            if shape["slope"] is not None:
                text += f", Γ^{fmt(shape['slope'], shape['slope_se'], 2)} below Γ = {LOW_GAMMA:g}"
            if "line" in shape:
                text += (f"; at Γ = {shape['top']:.2g} 1/tau {fmt(*shape['rate'], 2)} /s, the low-Γ line "
                         f"{fmt(*shape['line'], 2)} /s")
            text += (" (weighted fits of ln(1/tau) on ln Γ; paper: ~Γ^1 at low Γ, then saturating; zero-g scaling of "
                     "the equations, brief §7: Γ^0.5)")
            bounds = [combine([rule_interval(t, e, 10, math.inf)[0]] + ([rule_interval(t, e, 30, 300)[0]] if g < 1 else []))
                      for g, t, e, *_ in taus]
            v = combine(bounds + [shape_v])
            reasons = {DIFFERS: [], UNRESOLVED: []}
            for part in ("linear", "saturates"):
                if shape[part] != AGREES:
                    reasons[shape[part]].append(shape["why"][part])
            if shape["linear"] == DIFFERS and shape["slope"] < LINEAR_SLOPE[0]:
                reasons[DIFFERS][-1] += " (the zero-g scaling, tau ∝ 1/f, gives 0.5)"
            for g_, b_v in zip((g for g, *_ in taus), bounds):
                if b_v != AGREES:
                    reasons[b_v].append(f"tau at Γ = {g_:.2g} " + ("outside its range" if b_v == DIFFERS else
                                                                    "within errors of a bound"))
            reasons = reasons[DIFFERS] + reasons[UNRESOLVED]
            self.result(*claims[1], text, v, "" if v == AGREES else "; ".join(reasons), rule)
        if st:
            self.tau_split_row(st, zero, gamma)
        self.initial_speed_row(speed)
        ge = [(gamma(stg, p),) + stg.eps(p) + (stg.stat(p, "eps_raw_mean"), stg.stat(p, "eps_raw_stderr")) for p in grav]
        if ge:
            text = ", ".join(f"Γ = {g:.2g}: {eps_text(e, err, ev, raw, re_)} ({ev.flag()})" for g, e, err, ev, raw, re_ in ge)
            v, rule = rule_zero_nonzero_zero([ev.flag() for g, e, err, ev, *_ in ge])
            blocked = [(g, ev.unresolved_because()) for g, e, err, ev, *_ in ge if ev.unresolved_because()]
            reason = ("; ".join(f"Γ = {g:.2g}: {why}" for g, why in blocked) if blocked else
                      "fewer than three Γ values with gravity" if len(ge) < 3 else
                      "" if v == AGREES else "segregation not confined to intermediate Gamma")
            self.result(*claims[2], text, v, reason, rule)
        else:
            self.result(*claims[2], "–", NOT_RUN)

    def tau_split_row(self, st, points, gamma):
        """granseg's reading of Fig. 10 (no claim of the paper): tau = escape from the even state
        (the first time |eps_1| reaches ESCAPE_LEVEL) + growth to the plateau, each over seeds,
        and 1/time against Gamma for each (power_law_fit)."""
        parts = [(gamma(st, p),) + tau_split([r["summary"] for r in st.runs[p]]) for p in points]
        text = "; ".join(f"Γ = {g:.2g}: escape {fmt(e[0], e[1])} s, growth {fmt(w[0], w[1])} s" for g, e, w in parts)
        for name, k in (("escape", 0), ("growth", 1)):
            fit = power_law_fit([(g, split[k][0], split[k][1]) for g, *split in parts])
            if fit is not None:
                text += f"; 1/{name} ∝ Γ^{fmt(fit[0], fit[1], 2)}"
        self.result("Fig. 10 (granseg)", f"tau split at abs(eps_1) = {ESCAPE_LEVEL:g}: escape from the even state, "
                    "then growth to the plateau (not in the paper)", text, INFO, "",
                    "reported, no claim to test: means over seeds ± s.e.; exponents from weighted fits of "
                    "ln(1/time) on ln Γ (zero-g scaling: 0.5)")

    @staticmethod
    def initial_speed_data(st, zero, sv, scaled, gamma):
        """What the row "Fig. 10 (granseg, v0 ∝ f)" and Fig. 10c's fig10v fit use: fig10v's drives,
        whose initial speed scales with f, with fig10's drives below them at the same v0 / f (its
        lowest, by the study's design). A dict: "cells" (the text per drive), "taus", "escape",
        "growth" ([(Gamma, time, s.e.)] over the drives resolved with a tau error), "fits" (their
        power_law_fit, None under 3 drives), "ratio" (v0 per hertz), "fixed" (fig10's own tau fit),
        "notes" (what was left out and why); None without fig10v."""
        if not sv:
            return None

        def per_hz(s_, p):  # the point's initial speed per hertz of drive, or None
            v0 = s_.initial_speed(p)
            return v0 / s_.runs[p][0]["summary"]["drive"]["frequency"] if v0 else None

        ratios = [r for r in (per_hz(sv, p) for p in scaled) if r]
        ratio = sum(ratios) / len(ratios) if len(ratios) == len(scaled) and ratios else None
        notes = [] if ratio else ["fig10v's runs do not all record their initial speed (config.toml): no v0 per hertz"]
        shared = [p for p in zero if ratio and gamma(st, p) < gamma(sv, scaled[0])
                  and (per_hz(st, p) or 0.0) > 0.0 and abs(per_hz(st, p) / ratio - 1) < 0.01]
        if ratio and st and not shared:
            notes.append("no fig10 drive below fig10v's at its v0 per hertz")
        out = {"cells": [], "taus": [], "escape": [], "growth": [], "ratio": ratio, "notes": notes, "fits": {},
               "fixed": power_law_fit([(gamma(st, p),) + st.tau(p)[:2] for p in zero if st.tau(p)[0]]) if st else None}
        for s_, p in [(st, p) for p in shared] + [(sv, p) for p in scaled]:
            g = gamma(s_, p)
            tau, tau_err, bound = s_.tau(p)
            why = s_.evidence(p).unresolved_because()
            src = " (fig10's)" if s_ is st else ""
            if why or tau is None:
                out["cells"].append(f"Γ = {g:.2g}{src}: " + (why or (f"tau ≥ {fmt(bound)} s (censored)" if bound else "no tau")))
                continue
            esc, grow = tau_split([r["summary"] for r in s_.runs[p]])
            cell = f"Γ = {g:.2g}{src}: tau {fmt(tau, tau_err)} s, escape {fmt(esc[0], esc[1])} s, growth {fmt(grow[0], grow[1])} s"
            if not tau_err:
                out["cells"].append(cell + " (tau without an error: a seed censored; not fitted)")
                continue
            out["cells"].append(cell)
            out["taus"].append((g, tau, tau_err))
            for name, m in (("escape", esc), ("growth", grow)):
                if m[1]:
                    out[name].append((g, m[0], m[1]))
        for name in ("taus", "escape", "growth"):
            out["fits"]["tau" if name == "taus" else name] = power_law_fit(out[name]) if len(out[name]) >= 3 else None
        return out

    def initial_speed_row(self, d):
        """granseg's check of Fig. 10 (no claim of the paper), from initial_speed_data: tau, its
        escape and growth (tau_split) per drive, their power laws in Gamma, and how far tau's
        exponent lies from fig10's (fixed v0) and from the zero-g scaling's 0.5."""
        claim = ("Fig. 10 (granseg, v0 ∝ f)", "zero g with the particles' initial speed scaled with the drive "
                 "(fig10v): 1/tau, 1/escape and 1/growth against Gamma (not in the paper)")
        if d is None:
            self.result(*claim, "–", NOT_RUN)
            return
        text = "; ".join(d["cells"])
        for name in ("tau", "escape", "growth"):
            f_ = d["fits"][name]
            if f_ is not None:
                text += f"; 1/{name} ∝ Γ^{fmt(f_[0], f_[1], 2)}"
        fit, fixed = d["fits"]["tau"], d["fixed"]
        if fit is not None:
            text += f" ({len(d['taus'])} drives" + (f"; v0 = {d['ratio']:.4g} m/s per Hz)" if d["ratio"] else ")")
            if fixed is not None:
                diff, diff_se = fit[0] - fixed[0], math.hypot(fit[1], fixed[1])
                text += (f"; tau's exponent minus fig10's (v0 = 0.1 m/s at every drive, Γ^{fmt(fixed[0], fixed[1], 2)}): "
                         f"{round(diff, 2) + 0.0:+.2f} ± {diff_se:.2f} ({abs(diff) / diff_se:.1f} combined s.e.)")
            diff = fit[0] - 0.5  # (+ 0.0: a difference rounding to -0 prints as +0.00)
            text += (f"; minus the zero-g scaling's 0.5: {round(diff, 2) + 0.0:+.2f} ± {fit[1]:.2f} "
                     f"({abs(diff) / fit[1]:.1f} s.e.)")
        if d["notes"]:
            text += " (" + "; ".join(d["notes"]) + ")"
        self.result(*claim, text, INFO, "",
                    "reported, no claim to test: medians (tau) and means (escape, growth) over seeds ± s.e.; exponents "
                    "from weighted fits of ln(1/time) on ln Γ over the drives resolved with an error (at least three); "
                    "the two exponents' errors combined as if independent (they share fig10's drive: conservative)")

    @staticmethod
    def seeds_for_slope(st, slope, slope_se):
        """What would resolve a trend rule's slope: the seeds per point that put it 3 s.e. from
        0, its s.e. falling as 1/sqrt(seeds) (the median's errors do), and their cost at the
        study's mean wall time per run; "" when no number of seeds would (a slope of 0)."""
        seeds = min(len(r) for r in st.runs.values())
        need = seeds_to_place(slope, slope_se, seeds, (0.0,), K_SIGNIFICANT)
        if need is None:
            return ""
        hours = hours_per_run([r for rs in st.runs.values() for r in rs])
        more = (need - seeds) * len(st.runs)
        return (f": a slope of this size would take about {need} seeds per position (s.e. falling as "
                f"1/sqrt(seeds)), {more} runs more, about {more * hours:.0f} core-hours at this study's "
                f"{hours:.2g} per run")

    # -----------------------------------------------------------------------------------------
    def fig11_12(self):
        claims = [("Fig. 11", "f = 20 Hz, A = 3 mm: eps falls from 0.44 to 0.36 as x_l goes from 10 to 35 mm"),
                  ("Fig. 11", "tau grows as the window moves towards the cool end"),
                  ("Fig. 12", "with gravity the window position matters more than without")]
        zero, grav = self.study("fig11"), self.study("fig12")
        if not zero:
            self.result(*claims[0], "–", NOT_RUN)
            self.result(*claims[1], "–", NOT_RUN)
        if not zero and not grav:
            self.result(*claims[2], "–", NOT_RUN)
            return
        def curve(st):
            pts = sorted(st.runs, key=lambda p: st.value(p, "window.center"))
            return [(1e3 * st.value(p, "window.center"),) + st.eps(p) + st.tau(p) for p in pts]
        fig, (a, b) = plt.subplots(1, 2, figsize=(12, 4.5))
        if zero:
            pts = sorted(zero.runs, key=lambda p: zero.value(p, "window.center"))
            self.eps_panel(a, zero, pts, lambda p: f"x_l = {1e3 * zero.value(p, 'window.center'):.0f} mm",
                           "(a) zero g: $|\\varepsilon_1(t)|$ (Fig. 11a)")
        for st, color, label in ((zero, COLORS[0], "zero g"), (grav, COLORS[1], "gravity (+x, towards the piston)")):
            if not st:
                continue
            cv = [x for x in curve(st) if x[1] is not None]
            b.errorbar([x[0] for x in cv], [x[1] for x in cv], yerr=[x[2] or 0 for x in cv], marker="o", capsize=3,
                       color=color, label=f"$\\varepsilon$, {label}")
        if zero:
            # The paper gives Fig. 11's end points in its text only (brief section 6).
            b.plot([10, 35], [0.44, 0.36], ls=":", marker="x", color="0.45", label="$\\varepsilon$, paper (text): 0.44 → 0.36")
            cv = [x for x in curve(zero) if x[4]]
            if cv:
                bt = b.twinx()
                bt.errorbar([x[0] for x in cv], [x[4] for x in cv], yerr=[x[5] or 0 for x in cv], marker="^",
                            capsize=3, color="#ff7f0e", label="τ, zero g")
                bt.set_ylabel("τ [s]")
                bt.set_ylim(bottom=0)
                bt.legend(loc="upper right", fontsize="small")
        b.set_xlabel("window position x_l [mm] (L = x_l + 60 mm)")
        b.set_ylabel("steady $\\varepsilon$")
        b.set_ylim(-0.01, 0.52)
        b.legend(loc="upper left", fontsize="small")
        b.set_title("(b) $\\varepsilon$ and τ vs x_l (Fig. 11b, 12)", fontsize="medium")
        some = zero or grav
        fig.suptitle(f"Double cell, N = {some.runs[next(iter(some.runs))][0]['summary']['N']}, "
                     + conditions(some).split(", window")[0])
        fig.tight_layout()
        self.figures.append(("Fig. 11-12: window position", save(fig, self.root, "fig11_12_window.png")))
        def blocked_by(cv):
            return [(x, ev.unresolved_because()) for x, e, err, ev, *_ in cv if ev.unresolved_because()]

        def eps_list(cv):
            return ", ".join(f"x_l = {x:.0f} mm: {fmt(e, err) if e is not None else 'not resolved'}"
                             for x, e, err, *_ in cv)

        def traffic(st):
            """(x_l mm, mean, s.e.) of the steady window traffic over each position's seeds."""
            out = []
            for p in sorted(st.runs, key=lambda p: st.value(p, "window.center")):
                rates = [r for r in (steady_window_traffic(run) for run in st.runs[p]) if r is not None]
                if rates:
                    se = statistics.stdev(rates) / math.sqrt(len(rates)) if len(rates) > 1 else None
                    out.append((1e3 * st.value(p, "window.center"), statistics.fmean(rates), se))
            return out

        def traffic_text(tr):
            """The traffic at the nearest and farthest positions, as a clause: "" without two, or
            where it does not fall from the first to the last (the reasons it is quoted in say so)."""
            if len(tr) < 2 or not tr[0][1] > tr[-1][1]:
                return ""
            return (f"steady window traffic {fmt(tr[0][1], tr[0][2])} /s at x_l = {tr[0][0]:.0f} mm against "
                    f"{fmt(tr[-1][1], tr[-1][2])} /s at {tr[-1][0]:.0f} mm, crossings both ways, mean over seeds")

        if zero:
            cv = curve(zero)
            text = eps_list(cv)
            tr = traffic(zero)
            rule = ("eps at the smallest x_l " + rule_interval(0, 0, 0.36, 0.52)[1].split(" ", 1)[1]
                    + ", at the largest inside [0.28, 0.44] (0.44 and 0.36 ± 0.08), and the first exceeds the last by "
                    + f"{K_SIGNIFICANT:g} s.e.; every x_l resolved")
            blocked = blocked_by(cv)
            if blocked:
                self.result(*claims[0], text, UNRESOLVED, "; ".join(f"x_l = {x:.0f} mm: {why}" for x, why in blocked), rule)
            else:
                first, last = cv[0], cv[-1]
                v = combine([rule_interval(first[1], first[2], 0.36, 0.52)[0], rule_interval(last[1], last[2], 0.28, 0.44)[0],
                             rule_exceeds(first[1], first[2], last[1], last[2])[0]])
                if v == DIFFERS and last[1] > first[1]:
                    # The calibration's window and divider studies (docs/calibration.md) measured why.
                    why = ("eps rises with x_l where the paper's falls: near the cool end the window lies in the "
                           "dense cluster, which exchanges more (" + "; ".join(
                               x for x in (traffic_text(tr), "the single cell's F(N) there has no maximum") if x)
                           + "), and no "
                           "reading of the window nor a 2 mm divider changes the trend (docs/calibration.md); N is "
                           "granseg's choice, the paper gives none")
                elif v == DIFFERS:
                    why = "different values; N is granseg's choice, the paper gives none"
                else:
                    why = "" if v == AGREES else "within the errors of the bounds"
                self.result(*claims[0], text, v, why, rule)
            tv = [(x, t, te, b_, ev) for x, e, err, ev, t, te, b_ in cv]
            text = ", ".join(f"x_l = {x:.0f} mm: " + (f"{fmt(t, te)} s" if t is not None else
                                                       f"≥ {fmt(b_)} s (censored)" if b_ else "–") for x, t, te, b_, ev in tv)
            v, rule, slope, slope_se = rule_trend([(x, t, te) for x, t, te, b_, ev in tv if t is not None], -1,
                                                  "tau (medians over seeds)", "x_l")
            rule += "; every x_l resolved, none censored (each tau with an error)"
            blocked = [(x, ev.unresolved_because() or ("tau censored" if t is None else
                                                          "tau without an error (a seed censored, or one seed)"))
                       for x, t, te, b_, ev in tv if ev.unresolved_because() or t is None or te is None]
            if blocked or len(tv) < 3:
                self.result(*claims[1], text or "–", UNRESOLVED,
                            "; ".join(f"x_l = {x:.0f} mm: {why}" for x, why in blocked) or "fewer than three positions", rule)
            else:
                if slope is not None:
                    text += f"; slope {fmt(slope, slope_se, 2)} s per mm"
                why = ("" if v == AGREES else
                       "tau grows as the window moves away from the cool end: there the window's flux is smaller"
                       + (f" ({traffic_text(tr)})" if traffic_text(tr) else "") + " and eps larger, so more particles "
                       "move at a lower rate (the single cell's F(N) at 20 Hz, docs/calibration.md)" if v == DIFFERS else
                       "the slope within the errors" if slope is not None else "no slope: the positions coincide")
                if v == UNRESOLVED and slope is not None:
                    why += self.seeds_for_slope(zero, slope, slope_se)
                self.result(*claims[1], text, v, why, rule)
        if zero and grav:
            cz, cg = curve(zero), curve(grav)
            blocked = blocked_by(cz) + blocked_by(cg)
            rule = f"eps range over x_l (max - min) with gravity exceeds the zero-g range by {K_SIGNIFICANT:g} combined s.e.; every x_l resolved"

            def span(cv):
                hi = max(cv, key=lambda x: x[1])
                lo = min(cv, key=lambda x: x[1])
                return hi[1] - lo[1], math.hypot(hi[2] or 0.0, lo[2] or 0.0) if hi[2] is not None and lo[2] is not None else None

            if blocked:
                self.result(*claims[2], "zero g: " + eps_list(cz) + "; gravity: " + eps_list(cg), UNRESOLVED,
                            "; ".join(f"x_l = {x:.0f} mm: {why}" for x, why in blocked), rule)
            else:
                (rz, ez), (rg, eg) = span(cz), span(cg)
                v, _ = rule_exceeds(rg, eg, rz, ez)
                self.result(*claims[2], f"eps range over x_l: {fmt(rz, ez)} zero g, {fmt(rg, eg)} gravity", v,
                            "" if v == AGREES else ("the position matters less with gravity here" if v == DIFFERS
                                                    else "within the errors"), rule)
            self.notes.append("In the brief's window-position geometry (L = x_l + 60 mm) the window stays 60 mm from "
                              "the driven piston, so the paper's 'the window near the driven piston' (with gravity) "
                              "cannot be tested by Fig. 12's study; the rows marked (near) test it.")
        else:
            self.result(*claims[2], "–", NOT_RUN)

    # -----------------------------------------------------------------------------------------
    def gravity_near_piston(self):
        """granseg's variant of the gravity studies (studies/gravity_window_near_piston.toml): the
        SJ-10 cell with the window moved towards the driven piston, where particles reach it."""
        claims = [("Fig. 10b (near)", "with gravity: eps zero at low Gamma, nonzero at intermediate Gamma, zero again at "
                                      "high Gamma (granseg's window 10 mm from the driven piston; the brief's lies 60 mm "
                                      "away)"),
                  ("Fig. 12 (near)", "with gravity, segregation needs the window near the driven piston (granseg's cell "
                                     "of fixed L = 80 mm, the window 10-50 mm from the piston)")]
        st = self.study("gravity_window")
        if not st:
            self.not_run(claims)
            return
        length = next(iter(st.runs.values()))[0]["summary"]["geometry"]["length"]

        # Every point of the study, finished or not (an interim report must not take the nearest
        # finished window for the nearest window).
        def point(p):
            runs = st.runs.get(p["point"], [])
            e, err, ev = st.eps(p["point"])
            tests = sorted({r["summary"]["segregation"].get("test", "") for r in runs})
            return {"gamma": runs[0]["summary"]["drive"]["Gamma"] if runs else None,
                    "f": float(p["values"]["drive.frequency"]), "x": float(p["values"]["window.center"]),
                    "e": e, "err": err, "ev": ev, "tests": tests,
                    "raw": st.stat(p["point"], "eps_raw_mean"), "raw_err": st.stat(p["point"], "eps_raw_stderr")}

        pts = [point(p) for p in st.points]
        near = max(q["x"] for q in pts)
        scan = sorted((q for q in pts if q["x"] == near), key=lambda q: q["f"])
        drive = min((q["f"] for q in pts if q["x"] != near), default=None)
        where = sorted((q for q in pts if drive is not None and q["f"] == drive), key=lambda q: -q["x"])

        def describe(q, key):
            how = (f", {' and '.join(t.replace('_', ' ') for t in q['tests'] if t.endswith('exchange'))}"
                   if any(t.endswith("exchange") for t in q["tests"]) else "")
            return f"{key(q)}: {eps_text(q['e'], q['err'], q['ev'], q['raw'], q['raw_err'])} ({q['ev'].flag()}{how})"

        def blocked(qs, key):
            return "; ".join(f"{key(q)}: {q['ev'].unresolved_because()}" for q in qs if q["ev"].unresolved_because())

        def gamma_key(q):
            return f"Γ = {q['gamma']:.2g}" if q["gamma"] is not None else f"f = {q['f']:g} Hz"

        text = f"window {1e3 * (length - near):.0f} mm from the piston: " + ", ".join(describe(q, gamma_key) for q in scan)
        v, rule = rule_zero_nonzero_zero([q["ev"].flag() for q in scan])
        why = blocked(scan, gamma_key) or ("fewer than three Γ values" if len(scan) < 3 else
                                           "" if v == AGREES else "segregation not confined to intermediate Gamma")
        self.result(*claims[0], text, v, why, rule)

        def dist_key(q):
            return f"{1e3 * (length - q['x']):.0f} mm from the piston"

        if len(where) < 2:
            self.result(*claims[1], "–", NOT_RUN, "fewer than two window positions at one drive")
        else:
            text = f"f = {drive:g} Hz: " + ", ".join(describe(q, dist_key) for q in where)
            v, rule = rule_needs_near([q["ev"].flag() for q in where])
            why = blocked(where, dist_key) or ("" if v == AGREES else "segregation does not need the window near the piston here")
            self.result(*claims[1], text, v, why, rule + " (no or slow exchange counts as not segregated: the particles "
                        "do not reach the window)")
        self.notes.append("Rows marked (near) come from granseg's variant studies/gravity_window_near_piston.toml: with "
                          "gravity towards the driven piston the brief's window lies 54 mm above the piston's face, "
                          "reached by about a particle a minute, so the brief's geometry can only show no segregation "
                          "(fig10b, fig12); the variant moves the window towards the piston in the SJ-10 cell.")

    # -----------------------------------------------------------------------------------------
    def sensitivity(self):
        """Each variant's plateau and development beside the default's (k = 1e4 N/m, dt = t_c / 10).
        The comparison reads what every run has whatever its verdict: eps_raw (mean |eps_1| over
        the last quarter: the plateau once it is reached) and the time |eps_1|'s centred 5 s mean
        first reaches 0.2 (segregation development), each over the seeds; so a variant whose runs
        are too short for the segregation test's verdict still shows whether it moved."""
        st = self.study("sensitivity")
        if not st:
            self.result("Sensitivity", SENSITIVITY_CLAIM, "–", NOT_RUN)
            return
        variants, labels = {}, {}
        for p in st.points:
            runs = st.runs.get(p["point"], [])
            if not runs:
                continue
            v = p["values"]
            key = (float(v["contact.particle.stiffness"]), float(v["run.dt_fraction"]))
            labels[key] = f"k = {key[0]:.0e} N/m, dt = t_c × {key[1]:g}"
            variants[key] = sensitivity_variant([r["summary"] for r in runs])
        baseline = (1.0e4, 0.1)
        if baseline not in variants:
            self.result("Sensitivity", SENSITIVITY_CLAIM, "; ".join(labels.values()), NOT_RUN,
                        "the default variant (k = 1e4 N/m, dt = t_c × 0.1) has no runs")
            return
        lines = []
        for key, q in variants.items():
            text = (f"{labels[key]}: eps_raw {fmt(q['eps_raw'][0], q['eps_raw'][1])}, "
                    + (f"abs(eps_1) reaches {DEVELOPMENT_LEVEL:g} at {fmt(q['t_dev'][0], q['t_dev'][1])} s" if q["t_dev"][2]
                       else f"abs(eps_1) never reaches {DEVELOPMENT_LEVEL:g}")
                    + (f" ({q['t_dev'][2]} of {q['runs']} runs)" if 0 < q["t_dev"][2] < q["runs"] else "")
                    + f"; {q['segregated']} of {q['runs']} segregated")
            if key != baseline:
                shifts = sensitivity_shifts(variants[baseline], q)
                text += " — against the default: " + ", ".join(
                    f"{name} {fmt(d, e)} ({'shifted' if sig else 'no shift' if sig is not None else 'no error'})"
                    if d is not None else f"{name}: not in both" for name, d, e, sig in shifts)
            lines.append(text)
        self.result("Sensitivity", SENSITIVITY_CLAIM, "; ".join(lines), INFO, "",
                    f"reported, no claim to test; a variant shifted when it differs from the default by more than "
                    f"{K_SIGNIFICANT:g} combined s.e. over seeds (eps_raw and the time to abs(eps_1) = "
                    f"{DEVELOPMENT_LEVEL:g}, which every run has whatever its verdict)")

    # -----------------------------------------------------------------------------------------
    def write(self):
        mode = self.manifest["mode"]
        out = [f"# granseg reproduction report ({mode})", "",
               f"Build: {self.manifest['build']}. Studies: "
               + ", ".join(f"{s['name']} ({s['points']} points × {s['seeds']} seeds)" for s in self.manifest["studies"])
               + ". Each study's file in studies/ states the paper's parameters and granseg's choices.", ""]
        if "wall_time_s" in self.manifest:
            w = self.manifest["wall_time_s"]
            out += [f"Wall time of the runs: {int(w // 60)} min {w % 60:.0f} s on {self.manifest.get('workers', '?')} "
                    f"workers ({self.manifest.get('runs_reused', 0)} runs reused from an earlier invocation).", ""]
        if self.manifest.get("set"):
            out += ["Overrides for every run (`--set`): " + ", ".join(f"`{o}`" for o in self.manifest["set"]) + ".", ""]
        cal = self.calibrated
        if cal is not None:
            label = calibrated_label(cal)
            out += [f"Rows marked *calibrated* come from a second reproduction with {label} "
                    f"(build {cal.manifest['build']}; studies: "
                    + ", ".join(s["name"] for s in cal.manifest["studies"])
                    + "), judged by the same rules; the results it did not run have no such row.", ""]
        incomplete = {n: c for n, c in self.completeness.items() if c[0] < c[1]}
        if self.manifest.get("interim") or incomplete:
            done = sum(c[0] for c in self.completeness.values())
            total = sum(c[1] for c in self.completeness.values())
            missing = ", ".join(f"{n} {c[0]} of {c[1]}" for n, c in sorted(incomplete.items()))
            if self.manifest.get("interim"):
                out += [f"**Interim report** (`reproduce --interim`: nothing was run for it): {done} of {total} runs "
                        "finished. A row whose studies miss runs says so beside its verdict, which may change as they "
                        "finish" + (f": {missing}." if missing else "."), ""]
            else:
                out += [f"**Runs missing**: {done} of {total} runs are in the tables (the others failed: see the "
                        f"reproduction's log); a row whose studies miss runs says so beside its verdict: {missing}.", ""]
        if self.quick:
            out += ["**Quick mode**: short runs and one seed, to check the whole chain on 2 cores. Most of the",
                    "paper's results concern waiting times of 50-300 s and need `--full`; those rows say *not",
                    "resolved* rather than guess, with what it would take.", ""]
        out += ["Rules: a value lies inside (outside) a range when its ±2 standard-error interval does; a",
                "difference is significant beyond 3 combined standard errors. Errors of eps and tau are the",
                "standard errors over seeds (a claim about them needs 2 or more seeds), of profiles and rates",
                "the block errors of the runs. A point whose runs are not resolved (the segregation test,",
                "README.md), still changing, or whose tau is censored cannot make a row *agree*.", ""]
        out += ["| figure | the paper reports | granseg measured | rule (tolerance) | verdict | likely reason where it differs, or what it would take |",
                "|---|---|---|---|---|---|"]
        placed = set()
        for fig_, claim, measured, rule, verdict, reason in self.rows:
            out.append(f"| {fig_} | {claim} | {measured} | {rule} | {verdict_cell(verdict, fig_, self)} | {reason} |")
            if (fig_, claim) in placed:
                continue
            placed.add((fig_, claim))
            for c_fig, c_claim, c_measured, c_rule, c_verdict, c_reason in calibrated_rows(cal, fig_, claim):
                out.append(f"| {c_fig} *calibrated* | ({calibrated_label(cal)}) | {c_measured} | {c_rule} | "
                           f"{verdict_cell(c_verdict, c_fig, cal)} | {c_reason} |")
        # A calibrated result the default has no row for (its claim worded otherwise): at the end, not dropped.
        for c_fig, c_claim, c_measured, c_rule, c_verdict, c_reason in (cal.rows if cal is not None else []):
            if c_verdict != NOT_RUN and (c_fig, c_claim) not in placed:
                out.append(f"| {c_fig} *calibrated* | {c_claim} ({calibrated_label(cal)}) | {c_measured} | {c_rule} | "
                           f"{verdict_cell(c_verdict, c_fig, cal)} | {c_reason} |")
        out.append("")
        for n in self.notes:
            out += [f"- {n}"]
        out.append("")
        for title, path in self.figures:
            out += [f"## {title}", "", f"![{title}]({path})", ""]
        with open(os.path.join(self.root, "report.md"), "w") as f:
            f.write("\n".join(out))


def calibrated_label(cal):
    """The overrides of a calibrated reproduction, as the report names them."""
    sets = cal.manifest.get("set") or []
    return ", ".join(f"`{o}`" for o in sets) if sets else "the same settings (no `--set`)"


def calibrated_rows(cal, figure, claim):
    """The calibrated reproduction's rows for one result of the paper (none where it did not run)."""
    if cal is None:
        return []
    return [r for r in cal.rows if r[0] == figure and r[1] == claim and r[4] != NOT_RUN]


def build(root):
    """Every result of the paper from one reproduction directory."""
    r = Report(root)
    r.fig4()
    model_dir = r.fig6()
    r.fig8()
    r.fig9(model_dir)
    r.fig10()
    r.fig11_12()
    r.gravity_near_piston()
    r.sensitivity()
    return r


def conditions(st):
    """The drive, N and window of a study's first run, from its summary.json."""
    for runs in st.runs.values():
        sm = runs[0]["summary"]
        d, g = sm.get("drive", {}), sm.get("geometry", {})
        parts = [f"f = {d.get('frequency', float('nan')):.3g} Hz", f"A = {1e3 * d.get('amplitude', float('nan')):.3g} mm",
                 f"Γ = {d.get('Gamma', float('nan')):.3g}"]
        if "window_center" in g:
            parts.append(f"window x_l = {1e3 * g['window_center']:.3g} mm")
        return ", ".join(parts)
    return ""


def eps_text(e, err, ev, raw=None, raw_err=None):
    """eps of a point as the report shows it: the resolved value, or what is known instead."""
    if e is not None and not ev.still_changing:
        return fmt(e, err)
    if ev.still_changing:
        return f"≥ {fmt(e if e is not None else raw)} (still changing)"
    return f"not resolved (mean abs(eps_1) {fmt(raw, raw_err)})"


def nearest_number(rows, key, x, column, within=0.02):
    """rows[column] (a number) of the row whose key is nearest x, if within 2 % of x."""
    best = min(rows, key=lambda r: abs(float(r[key]) - x), default=None)
    if best is None or abs(float(best[key]) - x) > within * x:
        return None
    return number(best[column])


def table_at(rows, n):
    """(rate, its standard error) of a flux table (N, rate, rate_stderr rows) at count n, linear
    between the two counts around it (errors combined as independent); None outside the table."""
    pts = sorted((float(r["N"]), float(r["rate"]), float(r["rate_stderr"] or 0.0)) for r in rows if r["rate"] != "")
    for (n0, f0, e0), (n1, f1, e1) in zip(pts, pts[1:]):
        if n0 <= n <= n1 and n1 > n0:
            w = (n - n0) / (n1 - n0)
            return (1 - w) * f0 + w * f1, math.hypot((1 - w) * e0, w * e1)
    return None


def zero_crossing(points):
    """Where the least-squares line through (N, rate) points reaches 0: (N_0, its s.e. by the
    delta method, the slope, its s.e.), from 3 or more distinct N and 4 or more points with the
    slope negative beyond the Student-t quantile (k - 2 degrees of freedom) of a two-sided 3
    sigma (0.27 %) times its standard error (the residual scatter's); None otherwise."""
    from scipy.stats import t as student_t
    if len({n for n, _ in points}) < 3 or len(points) < 4:
        return None
    k = len(points)
    slope, intercept, _ = linear_fit([n for n, _ in points], [r for _, r in points])
    mx = statistics.fmean(n for n, _ in points)
    my = intercept + slope * mx
    sxx = sum((n - mx) ** 2 for n, _ in points)
    resid = sum((r - intercept - slope * n) ** 2 for n, r in points) / (k - 2)
    slope_se = math.sqrt(resid / sxx)
    if not slope + student_t.ppf(1 - THREE_SIGMA_TAIL / 2, k - 2) * slope_se < 0:
        return None
    # rate = my + slope (N - mx) = 0 at N_0 = mx - my / slope; my and slope are uncorrelated.
    n0 = mx - my / slope
    my_se = math.sqrt(resid / k)
    n0_se = math.hypot(my_se / slope, my * slope_se / slope ** 2)
    return n0, n0_se, slope, slope_se


def study_model_window(study_dir):
    """The window the study's flux model uses ([analysis] model_window of its sweep.toml)."""
    path = os.path.join(study_dir, "sweep.toml")
    if not os.path.exists(path):
        return None
    import tomllib
    with open(path, "rb") as f:
        return tomllib.load(f).get("analysis", {}).get("model_window")


def window_center(name):
    digits = "".join(ch for ch in name if ch.isdigit() or ch == ".")
    return float(digits) if digits else 0.0


def main(argv):
    args = argv[1:]
    calibrated = None
    if "--calibrated" in args:
        k = args.index("--calibrated")
        if k + 1 >= len(args):
            print("granseg report: --calibrated needs a reproduction directory", file=sys.stderr)
            return 2
        calibrated = args[k + 1]
        del args[k:k + 2]
    if len(args) != 1:
        print(__doc__, file=sys.stderr)
        return 2
    for d in [args[0]] + ([calibrated] if calibrated else []):
        if not os.path.exists(os.path.join(d, "reproduce.json")):
            print(f"granseg report: {d} holds no reproduce.json (not a granseg reproduce directory)", file=sys.stderr)
            return 2
    r = build(args[0])
    if calibrated:
        r.calibrated = build(calibrated)
    r.write()
    extra = "" if not calibrated else f", {sum(1 for x in r.calibrated.rows if x[4] != NOT_RUN)} calibrated"
    print(f"granseg report: wrote {os.path.join(args[0], 'report.md')} ({len(r.rows)} results{extra}, "
          f"{len(r.figures)} figures)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
