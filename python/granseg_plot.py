#!/usr/bin/env python3
"""PNG figures of a granseg run directory.

    granseg plot DIR [--model MODEL_DIR]     (or: /usr/bin/python3 python/granseg_plot.py DIR ...)

Writes into DIR:
  profile.png   density profile along the vibration axis (paper Fig. 4), with block errors
  energy.png    energy series: kinetic, rotational, elastic; work by walls, dissipation, balance
and for a double (two-compartment) cell:
  eps1.png      segregation eps_1(t) = (N_1 - N/2)/N (paper Fig. 5), steady eps and tau
  fluxes.png    flux through the window per direction, 1->2 and 2->1 (paper Fig. 8)
  topview.png   top view (x-y) of snapshots at four times of the run (paper Fig. 7)
For a sweep directory (granseg sweep):
  sweep.png     eps and tau (mean and standard error over the seeds) against the first swept key,
                one line per combination of the other keys; with --model MODEL_DIR (granseg model
                --bifurcation) the model's fixed points are drawn over eps (paper Fig. 9b)
  flux_groups.png  with [analysis] flux_table and keys swept beside particles.count (the
                calibration sweeps): F(N) of each choice for the model window (flux/gNNN/flux.csv),
                and each choice's critical N_c with its bootstrap spread (flux/critical.csv)
For a flux scan directory (granseg flux):
  flux.png      F(N): steady collision rate per window with block errors (paper Fig. 6a)
For a flux-model directory (granseg model):
  model_flux.png      the measured F(N) of the window and the interpolant the model uses
  model_eps.png       |eps_1(t)| of the model, with the DEM run's when compared (paper Fig. 6b)
  bifurcation.png     steady eps versus total N, stable and unstable branches (model Fig. 9b)
For a design directory (granseg design: design.csv and a summary.json of kind "design"):
  figures/design_<drive>.png  one per drive: maps over window centre x N of the flux model's eps(T)
                      and tau (censored: tau > model horizon; no segregation; no model value hatched),
                      the feasible region outlined, DEM-confirmed candidates circled, the best starred
  figures/confirm.png the confirmed candidates (confirm.csv): eps(T) and tau, flux model beside DEM
                      (a censored DEM tau drawn as its lower bound with an upward arrow)
A plot whose inputs are missing is skipped with a message.
"""
import csv
import glob
import json
import math
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
from matplotlib.patches import Circle, Rectangle  # noqa: E402

FLUX_MEAN_WINDOW = 1.0  # [s] running mean of the fluxes, long against the drive period
ELASTIC_MEAN_WINDOW = 1.0  # [s] running mean of the elastic energy, long against a contact
# Exit status for a directory that is not one granseg plot draws (granseg's usage status;
# granseg plot passes it on). Any other failure (a traceback) exits 1.
USAGE_ERROR = 2


def skip(name, why):
    print(f"granseg plot: skipping {name}: {why}", file=sys.stderr)


def save(fig, run_dir, name):
    out = os.path.join(run_dir, name)
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    cols = {name: [] for name in header}
    for r in body:
        for name, v in zip(header, r):
            cols[name].append(float(v))
    return cols


def read_rows(path):
    """Rows of a CSV file as dicts of strings (for tables with text columns)."""
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


WINDOW_COLORS = ["#4477aa", "#ee6677", "#228833", "#ccbb44", "#66ccee", "#aa3377"]


def plot_flux_scan(flux_dir):
    rows = read_rows(os.path.join(flux_dir, "flux.csv"))
    windows = list(dict.fromkeys(r["window"] for r in rows))
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for k, w in enumerate(windows):
        pts = sorted((int(r["N"]), float(r["rate"]), float(r["rate_stderr"])) for r in rows if r["window"] == w)
        ax.errorbar([p[0] for p in pts], [p[1] for p in pts], yerr=[p[2] for p in pts], marker="o", ms=4,
                    capsize=2, lw=1, color=WINDOW_COLORS[k % len(WINDOW_COLORS)], label=f"window {w}")
    ax.set_xlabel("N (particles in the single cell)")
    ax.set_ylabel("F(N): window collisions per second")
    base = read_toml(os.path.join(flux_dir, "base_config.toml"))
    counts = sorted({int(r["N"]) for r in rows})
    ax.set_title(f"Flux function, N = {counts[0]}-{counts[-1]} ({len(counts)} counts)\n"
                 + config_caption(base, n=False), fontsize="medium")
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    ax.legend(fontsize="small")
    fig.tight_layout()
    return save(fig, flux_dir, "flux.png")


def read_toml(path):
    """A resolved config (config.toml, base_config.toml) as a dict, or None when unreadable."""
    try:
        import tomllib  # Python 3.11 (Debian 12's python3)
    except ImportError:
        return None
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except (OSError, ValueError):
        return None


def gamma_of(drive):
    """Gamma = A (2 pi f)^2 / g, the drive's peak acceleration in units of g."""
    return drive["amplitude"] * (2.0 * math.pi * drive["frequency"]) ** 2 / 9.80665


def config_caption(config, n=True, seeds=None, duration=True):
    """'N = 2000, f = 10 Hz, A = 3 mm (Gamma = 1.21), 60 s, seed 1' from a resolved config."""
    if not config:
        return "(no resolved config found)"
    parts = []
    if n:
        parts.append(f"N = {config['particles']['count']}")
    drive = config.get("drive", {})
    if "frequency" in drive and "amplitude" in drive:
        parts.append(f"f = {drive['frequency']:g} Hz, A = {1e3 * drive['amplitude']:g} mm "
                     f"($\\Gamma$ = {gamma_of(drive):.3g})")
    gravity = config.get("gravity", {}).get("vector")
    if gravity and any(gravity):
        parts.append(f"g = ({', '.join(f'{v:g}' for v in gravity)}) m/s$^2$")
    if duration:
        run = config["run"]
        # An adaptive run (run.until_steady) has no fixed duration: its range is what the config says.
        if run.get("until_steady"):
            parts.append(f"until steady, {run['min_duration']:g}-{run['max_duration']:g} s")
        else:
            parts.append(f"{run['duration']:g} s")
    if seeds is None:
        seeds = [config["run"]["seed"]]
    if seeds:
        seeds = sorted(seeds)
        if len(seeds) == 1:
            parts.append(f"seed {seeds[0]}")
        elif seeds == list(range(seeds[0], seeds[-1] + 1)):
            parts.append(f"seeds {seeds[0]}-{seeds[-1]}")
        else:
            parts.append("seeds " + ", ".join(str(x) for x in seeds))
    return ", ".join(parts)


def plot_sweep(sweep_dir, model_dir=None):
    rows = read_rows(os.path.join(sweep_dir, "points.csv"))
    fixed = {"point", "runs", "eps_mean", "eps_stderr", "tau_mean", "tau_stderr", "tau_runs", "segregated_fraction"}
    keys = [k for k in rows[0].keys() if k not in fixed] if rows else []
    if not keys:
        skip("sweep.png", "points.csv has no swept key")
        return None
    x_key, others = keys[0], keys[1:]

    def number(text):
        try:
            return float(text)
        except ValueError:
            return None

    if any(number(r[x_key]) is None for r in rows):
        skip("sweep.png", f"the first swept key {x_key} is not a number")
        return None
    groups = {}
    for r in rows:
        groups.setdefault(tuple(r[k] for k in others), []).append(r)
    fig, (ax_eps, ax_tau) = plt.subplots(1, 2, figsize=(11, 4.5))
    plotted = set()
    for k, (label, rs) in enumerate(sorted(groups.items())):
        rs = sorted(rs, key=lambda r: number(r[x_key]))
        color = WINDOW_COLORS[k % len(WINDOW_COLORS)]
        name = ", ".join(f"{o} = {v}" for o, v in zip(others, label)) or None
        for ax, col in ((ax_eps, "eps"), (ax_tau, "tau")):
            pts = [(number(r[x_key]), number(r[col + "_mean"]), number(r[col + "_stderr"]) or 0.0)
                   for r in rs if r[col + "_mean"] != ""]
            if pts:
                plotted.add(col)
                ax.errorbar([p[0] for p in pts], [p[1] for p in pts], yerr=[p[2] for p in pts], marker="o", ms=4,
                            capsize=2, color=color, label=name)
    if model_dir:
        bif = os.path.join(model_dir, "bifurcation.csv")
        if os.path.exists(bif):
            with open(os.path.join(model_dir, "summary.json")) as f:
                msum = json.load(f)
            brow = read_rows(bif)
            for kind, style in (("stable", dict(color="0.3", lw=1.2)), ("unstable", dict(color="0.6", lw=1, ls="--"))):
                pts = sorted((float(r["total_N"]), float(r["eps"])) for r in brow if r["stability"] == kind)
                if pts:
                    ax_eps.plot([p[0] for p in pts], [p[1] for p in pts], ls="none", marker=".", ms=2,
                                color=style["color"],
                                label=f"flux model, {kind} (window {msum.get('window', '?')})")
            lo = min(number(r[x_key]) for r in rows)
            hi = max(number(r[x_key]) for r in rows)
            ax_eps.set_xlim(lo - 0.1 * (hi - lo), hi + 0.1 * (hi - lo))
            ax_eps.legend(fontsize="small")
        else:
            skip("model overlay in sweep.png", f"{bif} not found (run granseg model --bifurcation)")
    ax_eps.set_ylabel("steady $\\varepsilon$")
    ax_eps.set_ylim(-0.01, 0.52)
    ax_tau.set_ylabel("$\\tau$ [s] (segregated runs)")
    ax_tau.set_ylim(bottom=0)
    for ax, col in ((ax_eps, "eps"), (ax_tau, "tau")):
        ax.set_xlabel(x_key)
        if col not in plotted:
            # No point has the value: every run not resolved, not segregated or unfinished.
            ax.text(0.5, 0.5, f"no point has a {col}\n(see results.csv: verdict per run)", transform=ax.transAxes,
                    ha="center", va="center", color="0.4")
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize="small")
    runs = sum(int(r["runs"]) for r in rows)
    configs = sorted(glob.glob(os.path.join(sweep_dir, "runs", "*", "s*", "config.toml")))
    seeds = None
    results = os.path.join(sweep_dir, "results.csv")
    if os.path.exists(results):
        seeds = sorted({int(r["seed"]) for r in read_rows(results) if r.get("seed", "").isdigit()})
    swept = set(keys)
    caption = config_caption(read_toml(configs[0]) if configs else None, n="particles.count" not in swept,
                             seeds=seeds, duration="run.duration" not in swept)
    fig.suptitle(f"Sweep over {x_key}: {len(rows)} points, {runs} runs (error bars: standard error over seeds)\n"
                 f"{caption}" + (" (first run's config; the swept keys vary)" if configs else ""), fontsize="medium")
    fig.tight_layout()
    return save(fig, sweep_dir, "sweep.png")


def plot_flux_groups(sweep_dir):
    """F(N) per choice of the keys swept beside particles.count, and each choice's N_c."""
    index_path = os.path.join(sweep_dir, "flux", "index.csv")
    groups = read_rows(index_path)
    keys = [k for k in groups[0].keys() if k != "group"] if groups else []
    critical_path = os.path.join(sweep_dir, "flux", "critical.csv")
    critical = {r["group"]: r for r in read_rows(critical_path)} if os.path.exists(critical_path) else {}
    window = next((r["window"] for r in critical.values() if r.get("window")), None)
    fig, (ax_f, ax_c) = plt.subplots(1, 2, figsize=(12, 4.8), gridspec_kw={"width_ratios": [3, 2]})
    labels, ncs, errs = [], [], []
    def short(value):
        try:
            return f"{float(value):.4g}"
        except ValueError:
            return value

    for k, g in enumerate(groups):
        label = ", ".join(f"{key.split('.')[-2] + '.' if key.count('.') > 1 else ''}{key.split('.')[-1]} = "
                          f"{short(g[key])}" for key in keys)
        table = os.path.join(sweep_dir, "flux", g["group"], "flux.csv")
        if not os.path.exists(table):
            continue
        rows = read_rows(table)
        w = window or rows[0]["window"]
        pts = sorted((int(r["N"]), float(r["rate"]), float(r["rate_stderr"])) for r in rows if r["window"] == w)
        color = plt.cm.viridis(k / max(1, len(groups) - 1))
        ax_f.errorbar([p[0] for p in pts], [p[1] for p in pts], yerr=[p[2] for p in pts], marker="o", ms=3,
                      capsize=2, lw=1, color=color, label=label)
        c = critical.get(g["group"], {})
        done = f" ({c['counts_finished']}/{c['counts_planned']} counts)" if c.get("counts_planned") and \
            c.get("counts_finished") != c.get("counts_planned") else ""
        labels.append(label + done)
        ncs.append(number_or_none(c.get("critical_total_N", "")))
        errs.append(number_or_none(c.get("critical_total_N_stderr", "")) or 0.0)
    ax_f.set_xlabel("N (particles in the single cell)")
    ax_f.set_ylabel(f"F(N): collisions per second, window {window or '?'}")
    ax_f.set_xlim(left=0)
    top = ax_f.get_ylim()[1]
    ax_f.set_ylim(0, 1.3 * top)  # room for the legend above the curves
    ax_f.legend(fontsize="x-small", loc="upper left")
    ys = list(range(len(labels)))
    for y, nc, e in zip(ys, ncs, errs):
        if nc is None:
            ax_c.text(0.02, y, "no maximum of F in the table", va="center", fontsize="x-small",
                      transform=ax_c.get_yaxis_transform())
        else:
            ax_c.errorbar([nc], [y], xerr=[e], marker="s", ms=5, capsize=3, color="k")
    ax_c.set_yticks(ys)
    ax_c.set_yticklabels(labels, fontsize="x-small")
    ax_c.set_ylim(len(labels) - 0.5, -0.5)  # first group on top, none on the frame
    ax_c.set_xlabel("critical total $N_c$ = 2 x argmax F (bootstrap spread)")
    configs = sorted(glob.glob(os.path.join(sweep_dir, "runs", "*", "s*", "config.toml")))
    caption = config_caption(read_toml(configs[0]) if configs else None, n=False, seeds=[])
    fig.suptitle(f"Flux function per choice of {', '.join(keys)}\n{caption}", fontsize="medium")
    fig.tight_layout()
    return save(fig, sweep_dir, "flux_groups.png")


def flux_scan_caption(flux_file):
    """What the flux table was measured on (its scan's base_config.toml), for the model's titles."""
    base = read_toml(os.path.join(os.path.dirname(flux_file), "base_config.toml")) if flux_file else None
    if not base:
        return f"F(N) from {flux_file}"
    return "F(N) measured at " + config_caption(base, n=False)


def plot_model(model_dir):
    with open(os.path.join(model_dir, "summary.json")) as f:
        summary = json.load(f)
    with open(os.path.join(model_dir, "model_config.json")) as f:
        model_config = json.load(f)
    flux_caption = flux_scan_caption(model_config.get("flux"))
    written = []
    window = summary.get("window", "?")
    # The measured points and the interpolant.
    curve = read_csv(os.path.join(model_dir, "flux_function.csv"))
    data = read_csv(os.path.join(model_dir, "flux_input.csv"))
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.errorbar(data["N"], data["rate"], yerr=data["rate_stderr"], fmt="o", ms=4, capsize=2, color="#4477aa",
                label=f"measured, window {window}")
    smoothing = summary.get("smoothing", "pchip")
    label = "PCHIP interpolant used by the model" if smoothing == "pchip" else "log-cubic fit used by the model"
    fit = summary.get("fit", {})
    if fit.get("chi2_per_dof") is not None:
        label += f" ($\\chi^2$/dof = {fit['chi2_per_dof']:.2g})"
    ax.plot(curve["N"], curve["F"], color="#223355", lw=1.2, label=label)
    peak = summary["flux_peak"]
    nc = summary.get("critical_total_N")
    ax.axvline(peak["N"], color="#cc3311", ls=":", lw=1.2,
               label=f"peak N = {peak['N']:.0f}" + (f", $N_c$ = {nc:.0f}" if nc is not None else ", no $N_c$"))
    ax.set_xlabel("N")
    ax.set_ylabel("F(N) [1/s]")
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    ax.legend(fontsize="small")
    ax.set_title(f"Flux function fed to the flux model, window {window}\n{flux_caption}", fontsize="medium")
    fig.tight_layout()
    written.append(save(fig, model_dir, "model_flux.png"))

    ts_path = os.path.join(model_dir, "timeseries.csv")
    if os.path.exists(ts_path):
        ts = read_csv(ts_path)
        fig, ax = plt.subplots(figsize=(8, 4.5))
        cmp_path = os.path.join(model_dir, "comparison.json")
        if os.path.exists(cmp_path):
            with open(cmp_path) as f:
                cmp = json.load(f)
            dem_ts = os.path.join(cmp["dem_dir"], "timeseries.csv")
            if os.path.exists(dem_ts):
                dem = read_csv(dem_ts)
                ax.plot(dem["t"], [abs(e) for e in dem["eps_1"]], color="#4477aa", lw=0.8, alpha=0.7,
                        label="double-cell DEM $|\\varepsilon_1|$")
                if cmp["dem"]["segregated"]:
                    ax.axhline(cmp["dem"]["eps"], color="#4477aa", ls="--", lw=1,
                               label=f"DEM steady $\\varepsilon$ = {cmp['dem']['eps']:.3f}")
                else:
                    ax.plot([], [], " ", label="DEM: no segregation")
            else:
                skip("DEM curve in model_eps.png", f"{dem_ts} not found")
        ax.plot(ts["t"], [abs(e) for e in ts["eps_1"]], color="#cc3311", lw=1.8, label="flux model (Eq. 10)")
        seg = summary.get("segregation", {})
        if seg.get("segregated"):
            ax.axhline(seg["eps"], color="#cc3311", ls=":", lw=1, label=f"model steady $\\varepsilon$ = {seg['eps']:.3f}")
        else:
            note = f"flux model: no segregation at N = {summary.get('N', 0):.0f} within {summary.get('duration', 0):g} s"
            nc = summary.get("critical_total_N")
            if nc is None or summary.get("N", 0) < nc:
                note += ("\n(N below $N_c$" + (f" = {nc:.0f}" if nc is not None else "")
                         + ": the symmetric state $N_1 = N/2$ is stable)")
            ax.text(0.5, 0.6, note, transform=ax.transAxes, ha="center", va="center", color="#cc3311",
                    fontsize="large")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("$|\\varepsilon_1|$")
        ax.set_ylim(0, 0.52)
        ax.set_xlim(ts["t"][0], ts["t"][-1])
        dem_config = None
        if os.path.exists(cmp_path):
            dem_config = read_toml(os.path.join(cmp["dem_dir"], "config.toml"))
        title = (f"N = {summary.get('N', 0):.0f}, {summary.get('duration', 0):g} s, window {window}: flux model"
                 + (" vs double-cell DEM" if os.path.exists(cmp_path) else ""))
        title += "\n" + flux_caption
        if dem_config:
            title += "\nDEM: " + config_caption(dem_config)
        ax.set_title(title, fontsize="medium")
        ax.legend(loc="lower right", fontsize="small")
        fig.tight_layout()
        written.append(save(fig, model_dir, "model_eps.png"))

    bif_path = os.path.join(model_dir, "bifurcation.csv")
    if os.path.exists(bif_path):
        rows = read_rows(bif_path)
        fig, ax = plt.subplots(figsize=(7, 4.5))
        for kind, style in (("stable", dict(color="#223355", ms=3, marker="o", ls="none")),
                            ("unstable", dict(color="#cc3311", ms=2, marker="x", ls="none")),
                            ("marginal", dict(color="0.5", ms=3, marker="s", ls="none"))):
            pts = [(float(r["total_N"]), float(r["eps"])) for r in rows if r["stability"] == kind]
            if pts:
                ax.plot([p[0] for p in pts], [p[1] for p in pts], label=kind, **style)
        if summary.get("critical_total_N") is not None:
            ax.axvline(summary["critical_total_N"], color="0.4", ls=":", lw=1,
                       label=f"$N_c$ = {summary['critical_total_N']:.0f}")
        ax.set_xlabel("total N")
        ax.set_ylabel("steady $\\varepsilon$ (fixed points of Eq. 10)")
        ax.set_ylim(-0.01, 0.52)
        ax.set_title(f"Flux-model bifurcation, window {window}\n{flux_caption}", fontsize="medium")
        ax.legend(fontsize="small")
        fig.tight_layout()
        written.append(save(fig, model_dir, "bifurcation.png"))
    return written


# ---- design directories (granseg design) ----

DESIGN_OUTLINE_COLOR = "#ee3377"
DESIGN_NO_VALUE = dict(facecolor="0.85", edgecolor="0.55", hatch="//", lw=0)
DESIGN_CENSORED = dict(facecolor="white", edgecolor="0.15", hatch="xx", lw=0)
DESIGN_NOT_SEGREGATED = dict(facecolor="#bbddee", edgecolor="#6699bb", hatch="..", lw=0)
DESIGN_NUMBERS_MAX = 12  # numbers are written in the cells when the grid is at most this many cells each way


def number_or_none(text):
    """A CSV field as a float; None when empty or not a number."""
    try:
        v = float(text)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def flag(text):
    """A 0/1 CSV field as a bool (empty: False)."""
    v = number_or_none(text)
    return v is not None and v != 0


def is_design_dir(run_dir):
    """A granseg design output: design.csv beside a summary.json of kind "design"."""
    if not os.path.exists(os.path.join(run_dir, "design.csv")):
        return False
    try:
        with open(os.path.join(run_dir, "summary.json")) as f:
            return json.load(f).get("kind") == "design"
    except (OSError, ValueError, AttributeError):
        return False


def feasible_outline(feasible):
    """Edge segments of the feasible region of a grid of cells.

    feasible[i][j] (true/false) is the cell of row i (y from i to i + 1) and column j (x from j to
    j + 1). Returns the cell edges between a feasible cell and an infeasible one or the grid's border,
    each as ((x0, y0), (x1, y1)) with the smaller end first, sorted."""
    rows = len(feasible)

    def ok(i, j):
        return 0 <= i < rows and 0 <= j < len(feasible[i]) and bool(feasible[i][j])

    segments = []
    for i in range(rows):
        for j in range(len(feasible[i])):
            if not ok(i, j):
                continue
            if not ok(i - 1, j):
                segments.append(((j, i), (j + 1, i)))
            if not ok(i + 1, j):
                segments.append(((j, i + 1), (j + 1, i + 1)))
            if not ok(i, j - 1):
                segments.append(((j, i), (j, i + 1)))
            if not ok(i, j + 1):
                segments.append(((j + 1, i), (j + 1, i + 1)))
    return sorted(segments)


def drive_caption(row):
    """'f = 7 Hz, A = 2 mm (Gamma = 0.39), zero gravity' from a design.csv or confirm.csv row."""
    f = number_or_none(row.get("drive_frequency"))
    a = number_or_none(row.get("drive_amplitude"))
    gamma = number_or_none(row.get("gamma"))
    g = number_or_none(row.get("gravity"))
    parts = [f"f = {f:g} Hz" if f is not None else "f = ?",
             f"A = {1e3 * a:g} mm" if a is not None else "A = ?"]
    if gamma is not None:
        parts[-1] += f" ($\\Gamma$ = {gamma:.3g})"
    if g is None:
        parts.append("gravity ?")
    elif g == 0:
        parts.append("zero gravity")
    else:
        parts.append(f"g = {g:g} m/s$^2$")
    return ", ".join(parts)


def design_label(row):
    """'N=2400, x_l=20 mm, 7 Hz' for a candidate."""
    n = number_or_none(row.get("N"))
    x = number_or_none(row.get("window_center"))
    f = number_or_none(row.get("drive_frequency"))
    return (f"N={n:.0f}" if n is not None else "N=?") + ", " \
        + (f"x_l={1e3 * x:g} mm" if x is not None else "x_l=?") + ", " \
        + (f"{f:g} Hz" if f is not None else "? Hz")


def design_grid(rows):
    """The candidates of one drive on their grid: (Ns, windows, cell) with cell[i][j] the row of
    Ns[i] and windows[j] (None where the grid has no candidate)."""
    ns = sorted({number_or_none(r["N"]) for r in rows} - {None})
    windows = sorted({number_or_none(r["window_center"]) for r in rows} - {None})
    cell = [[None] * len(windows) for _ in ns]
    for r in rows:
        n, w = number_or_none(r["N"]), number_or_none(r["window_center"])
        if n is not None and w is not None:
            cell[ns.index(n)][windows.index(w)] = r
    return ns, windows, cell


def text_color(rgba):
    return "black" if 0.299 * rgba[0] + 0.587 * rgba[1] + 0.114 * rgba[2] > 0.5 else "white"


def draw_design_panel(fig, ax, ns, windows, cell, values, norm, cmap, cbar_label, fmt, special):
    """One map of the grid: values[i][j] (None: no number) coloured by norm/cmap and written with fmt
    in small grids, the special cells
    (dict (i, j) -> (style, cell text)) as hatched patches; the feasible outline, the confirmed
    candidates and the best one on top. Returns the legend handles of what was drawn."""
    import numpy as np
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    from matplotlib.patheffects import withStroke

    grid = np.ma.masked_invalid(np.array([[np.nan if v is None else v for v in row] for row in values], dtype=float))
    cm = plt.get_cmap(cmap).copy()
    cm.set_bad("white")
    mesh = ax.pcolormesh(range(len(windows) + 1), range(len(ns) + 1), grid, cmap=cm, norm=norm,
                         edgecolors="0.7", linewidth=0.3)
    fig.colorbar(mesh, ax=ax, label=cbar_label)
    handles = []
    seen = set()
    for (i, j), (style, _text) in special.items():
        ax.add_patch(Rectangle((j, i), 1, 1, **style[1]))
        if style[0] not in seen:
            seen.add(style[0])
            handles.append(Patch(label=style[0], **dict(style[1], lw=0.8)))
    numbers = len(ns) <= DESIGN_NUMBERS_MAX and len(windows) <= DESIGN_NUMBERS_MAX
    if numbers:
        for i in range(len(ns)):
            for j in range(len(windows)):
                if (i, j) in special:
                    # On a hatched cell: on a white box, to stay readable.
                    text, color, box = special[(i, j)][1], "black", dict(facecolor="white", edgecolor="none", pad=1.5)
                elif values[i][j] is not None:
                    text, color, box = fmt(values[i][j]), text_color(cm(norm(values[i][j]))), None
                else:
                    continue
                if text:
                    ax.text(j + 0.5, i + 0.5, text, ha="center", va="center", fontsize="small", color=color, bbox=box)
    feasible = [[r is not None and flag(r.get("feasible")) for r in row] for row in cell]
    segments = feasible_outline(feasible)
    for (x0, y0), (x1, y1) in segments:
        ax.plot([x0, x1], [y0, y1], color=DESIGN_OUTLINE_COLOR, lw=2.5, solid_capstyle="round", clip_on=False)
    if segments:
        handles.append(Line2D([], [], color=DESIGN_OUTLINE_COLOR, lw=2.5, label="feasible region"))
    else:
        handles.append(Patch(facecolor="none", edgecolor="none", label="no feasible candidate"))
    confirmed = [(j + 0.5, i + 0.5) for i, row in enumerate(cell) for j, r in enumerate(row)
                 if r is not None and flag(r.get("confirmed"))]
    best = [(j + 0.5, i + 0.5) for i, row in enumerate(cell) for j, r in enumerate(row)
            if r is not None and number_or_none(r.get("rank")) == 1]
    # Off the cell centre when numbers are written, so that the number stays readable.
    dy = 0.3 if numbers else 0.0
    if confirmed:
        ax.plot([p[0] for p in confirmed], [p[1] - dy for p in confirmed], ls="none", marker="o", ms=11,
                mfc="none", mec="black", mew=1.8, path_effects=[withStroke(linewidth=4, foreground="white")])
        handles.append(Line2D([], [], ls="none", marker="o", ms=9, mfc="none", mec="black", mew=1.8,
                              label="confirmed by DEM"))
    if best:
        ax.plot([p[0] for p in best], [p[1] - dy for p in best], ls="none", marker="*", ms=14,
                mfc="#ffcc00", mec="black", mew=0.8)
        handles.append(Line2D([], [], ls="none", marker="*", ms=12, mfc="#ffcc00", mec="black", mew=0.8,
                              label="best (rank 1)"))
    ax.set_xticks([j + 0.5 for j in range(len(windows))])
    ax.set_xticklabels([f"{1e3 * w:g}" for w in windows])
    ax.set_yticks([i + 0.5 for i in range(len(ns))])
    ax.set_yticklabels([f"{n:.0f}" for n in ns])
    # Many cells: every k-th tick label only.
    for ticks in (ax.get_xticklabels(), ax.get_yticklabels()):
        k = max(1, (len(ticks) + 11) // 12)
        for t, label in enumerate(ticks):
            label.set_visible(t % k == 0)
    ax.set_xlim(0, len(windows))
    ax.set_ylim(0, len(ns))
    ax.set_xlabel("window centre $x_l$ [mm]")
    ax.set_ylabel("N (particles in both compartments)")
    return handles


def plot_design_drive(design_dir, drive, rows, summary):
    from matplotlib.colors import LogNorm, Normalize

    ns, windows, cell = design_grid(rows)
    if not ns or not windows:
        skip(f"figures/design_{drive}.png", "no candidate with a number for N and window_center")
        return None
    T = summary.get("time_limit")
    T_text = f"T = {T:g} s" if isinstance(T, (int, float)) else "T = ?"

    def field(name):
        return [[number_or_none(r.get(name)) if r is not None else None for r in row] for row in cell]

    eps_T = field("model_eps_at_T")
    eps = field("model_eps")
    tau = field("model_tau")
    no_value = ("no model value", DESIGN_NO_VALUE)
    special_eps = {(i, j): (no_value, "") for i in range(len(ns)) for j in range(len(windows)) if eps_T[i][j] is None}
    special_tau = {}
    tau_values = [[None] * len(windows) for _ in ns]
    for i in range(len(ns)):
        for j in range(len(windows)):
            r = cell[i][j]
            if r is None or eps[i][j] is None:
                special_tau[(i, j)] = (no_value, "")
            elif eps[i][j] == 0:
                special_tau[(i, j)] = (("no segregation", DESIGN_NOT_SEGREGATED), "none")
            elif flag(r.get("model_tau_censored")) or tau[i][j] is None:
                text = f">{tau[i][j]:.0f}" if tau[i][j] is not None else ">"
                special_tau[(i, j)] = (("$\\tau$ > model horizon", DESIGN_CENSORED), text)
            else:
                tau_values[i][j] = tau[i][j]
    top = max([v for row in eps_T for v in row if v is not None] + [0.0])
    eps_norm = Normalize(vmin=0.0, vmax=top if top > 0 else 0.5)
    taus = [v for row in tau_values for v in row if v is not None and v > 0]
    if taus and max(taus) > 20 * min(taus):
        tau_norm = LogNorm(vmin=min(taus), vmax=max(taus))
    else:
        tau_norm = Normalize(vmin=0.0, vmax=max(taus) if taus else 1.0)

    fig, (ax_eps, ax_tau) = plt.subplots(1, 2, figsize=(13, 5.8))
    h_eps = draw_design_panel(fig, ax_eps, ns, windows, cell, eps_T, eps_norm, "viridis",
                              "eps(T), flux model", lambda v: f"{v:.2f}", special_eps)
    h_tau = draw_design_panel(fig, ax_tau, ns, windows, cell, tau_values, tau_norm, "plasma",
                              "tau [s], flux model", lambda v: f"{v:.0f}", special_tau)
    ax_eps.set_title(f"$\\varepsilon(T)$ of the flux model, {T_text}", fontsize="medium")
    ax_tau.set_title("$\\tau$ of the flux model [s]", fontsize="medium")
    for ax, handles in ((ax_eps, h_eps), (ax_tau, h_tau)):
        ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=3, fontsize="small",
                  frameon=False)
    feasible = sum(1 for r in rows if flag(r.get("feasible")))
    confirmed = sum(1 for r in rows if flag(r.get("confirmed")))
    title = (f"Design candidates, drive {drive}: {drive_caption(rows[0])}; {T_text}, "
             f"objective {summary.get('objective', '?')}\n"
             f"{len(rows)} candidates ({len(ns)} N x {len(windows)} windows), {feasible} feasible, "
             f"{confirmed} confirmed by DEM")
    reasons = sorted({r.get("reason", "") for r in rows if not flag(r.get("feasible"))} - {""})
    if not feasible and len(reasons) == 1:
        reason = reasons[0] if len(reasons[0]) <= 110 else reasons[0][:107] + "..."
        title += f"\nnone feasible: {reason}"
    fig.suptitle(title, fontsize="medium")
    fig.tight_layout()
    os.makedirs(os.path.join(design_dir, "figures"), exist_ok=True)
    safe = re.sub(r"[^A-Za-z0-9._+-]", "_", drive) or "_"
    return save(fig, design_dir, os.path.join("figures", f"design_{safe}.png"))


def plot_design_confirm(design_dir, rows, design_rows, summary):
    name = os.path.join("figures", "confirm.png")
    if not rows:
        skip(name, "confirm.csv has no rows")
        return None
    rows = sorted(rows, key=lambda r: (number_or_none(r.get("rank")) is None, number_or_none(r.get("rank")) or 0))
    by_candidate = {r.get("candidate"): r for r in design_rows}
    T = summary.get("time_limit")
    T_text = f"T = {T:g} s" if isinstance(T, (int, float)) else "T = ?"
    fig, (ax_eps, ax_tau) = plt.subplots(1, 2, figsize=(max(11.0, 4.0 * len(rows) + 3), 5.6))
    xs = list(range(len(rows)))
    off = 0.12
    model_style = dict(color="#cc3311", marker="s", ms=6, capsize=3, ls="none")
    dem_style = dict(color="#4477aa", marker="o", ms=6, capsize=3, ls="none")
    labels = {}

    def once(ax, key, text):
        if (ax, key) in labels:
            return None
        labels[(ax, key)] = True
        return text

    for x, r in zip(xs, rows):
        me, mes = number_or_none(r.get("model_eps_at_T")), number_or_none(r.get("model_eps_at_T_stderr"))
        de, des = number_or_none(r.get("dem_eps_at_T")), number_or_none(r.get("dem_eps_at_T_stderr"))
        if me is not None:
            ax_eps.errorbar([x - off], [me], yerr=[mes or 0.0], label=once(ax_eps, "m", "flux model"), **model_style)
        # What the agreement compares with the DEM: the model's value with the even state's
        # binomial fluctuation added (docs/design.md).
        mo, mos = number_or_none(r.get("model_eps_at_T_observed")), number_or_none(r.get("model_eps_at_T_observed_stderr"))
        if mo is not None:
            ax_eps.errorbar([x], [mo], yerr=[mos or 0.0], fmt="s", mfc="white", color=model_style.get("color", "C3"),
                            capsize=3, label=once(ax_eps, "mo", "flux model as a DEM run shows it (+ even-state fluctuation)"))
        if de is not None:
            ax_eps.errorbar([x + off], [de], yerr=[des] if des is not None else None,
                            label=once(ax_eps, "d", "DEM (mean over seeds)"), **dem_style)
            if des is None:
                ax_eps.annotate("no error bar\n(one seed)", (x + off, de), xytext=(6, 0), textcoords="offset points",
                                fontsize="x-small", va="center", color=dem_style["color"])
        # confirm.csv's model_tau_T: the model's tau within T, what the DEM's tau is compared with
        mt = number_or_none(r.get("model_tau_T", r.get("model_tau")))
        mts = number_or_none(r.get("model_tau_T_stderr", r.get("model_tau_stderr")))
        censored_model = "model_tau_T" not in r and flag(by_candidate.get(r.get("candidate"), {}).get("model_tau_censored"))
        if mt is not None and censored_model:
            ax_tau.plot([x - off], [mt], ls="none", marker="^", ms=8, color=model_style["color"],
                        label=once(ax_tau, "mc", "flux model, $\\tau$ > (censored)"))
        elif mt is not None:
            ax_tau.errorbar([x - off], [mt], yerr=[mts or 0.0], label=once(ax_tau, "m", "flux model"), **model_style)
        dt, lb = number_or_none(r.get("dem_tau")), number_or_none(r.get("dem_tau_lower_bound"))
        if r.get("dem_tau_kind") == "lower_bound" and dt is not None and lb is None:
            dt, lb = None, dt
        if dt is not None:
            ax_tau.plot([x + off], [dt], ls="none", marker="o", ms=6, color=dem_style["color"],
                        label=once(ax_tau, "d", "DEM (median over seeds)"))
        elif lb is not None:
            ax_tau.plot([x + off], [lb], ls="none", marker="^", ms=8, color=dem_style["color"],
                        label=once(ax_tau, "dc", "DEM, $\\tau$ > lower bound (censored)"))
            ax_tau.annotate("", xy=(x + off, lb), xytext=(0, 28), textcoords="offset points",
                            arrowprops=dict(arrowstyle="<-", color=dem_style["color"], lw=1.5))
            ax_tau.annotate("$\\tau$ >", (x + off, lb), xytext=(7, 14), textcoords="offset points",
                            fontsize="small", color=dem_style["color"])
        # The tau rule at 90 % of each run's own eps_raw whatever its verdict: what the model's
        # tau within T is (docs/design.md), drawn where the brief's tau is missing or beside it.
        t90 = number_or_none(r.get("dem_time_to_90pct_eps_raw"))
        if t90 is not None:
            ax_tau.plot([x + off], [t90], ls="none", marker="D", ms=6, mfc="white", color=dem_style["color"],
                        label=once(ax_tau, "d90", "DEM, time to 90 % of its eps_raw (median over seeds)"))
    ticks = []
    for r in rows:
        seeds = r.get("seeds", "") or "?"
        counts = ", ".join(f"{w} {r.get(c, '') or '?'}" for c, w in
                           (("dem_segregated", "seg."), ("dem_not_segregated", "not"), ("dem_not_resolved", "unres.")))
        ticks.append(f"{design_label(r)}\nrank {r.get('rank', '') or '?'}, {seeds} seed{'' if seeds == '1' else 's'}\n"
                     f"{counts}\n{r.get('agreement', '') or '-'}")
    for ax in (ax_eps, ax_tau):
        ax.set_xticks(xs)
        ax.set_xticklabels(ticks, fontsize="x-small")
        ax.set_xlim(-0.6, len(rows) - 0.4)
        ax.set_ylim(bottom=0)
        if labels and any(k[0] is ax for k in labels):
            ax.legend(fontsize="small", loc="best")
    top = ax_tau.get_ylim()[1]
    ax_tau.set_ylim(0, 1.25 * top)
    ax_eps.set_ylabel(f"$\\varepsilon(T)$, {T_text}")
    ax_tau.set_ylabel("$\\tau$ [s]")
    ax_eps.set_title(f"$\\varepsilon$ at {T_text}: flux model vs DEM", fontsize="medium")
    ax_tau.set_title("$\\tau$: flux model vs DEM", fontsize="medium")
    fig.suptitle(f"Confirmation of the design candidates by DEM ({len(rows)} candidates; error bars: standard error)",
                 fontsize="medium")
    fig.tight_layout()
    os.makedirs(os.path.join(design_dir, "figures"), exist_ok=True)
    return save(fig, design_dir, name)


DESIGN_COLUMNS = ["candidate", "drive", "N", "window_center", "model_eps", "model_tau", "model_tau_censored",
                  "model_eps_at_T", "feasible", "rank", "confirmed"]


def plot_design(design_dir):
    """figures/design_<drive>.png for each drive of design.csv, figures/confirm.png from confirm.csv."""
    design_path = os.path.join(design_dir, "design.csv")
    if not os.path.exists(design_path):
        skip("design figures", f"{design_path} not found")
        return []
    summary = {}
    try:
        with open(os.path.join(design_dir, "summary.json")) as f:
            summary = json.load(f)
    except (OSError, ValueError):
        skip("T in the design titles", "summary.json unreadable")
    rows = read_rows(design_path)
    if not rows:
        skip("design figures", "design.csv has no rows")
        return []
    missing = [c for c in DESIGN_COLUMNS if c not in rows[0]]
    if missing:
        skip("design figures", f"design.csv has no column {', '.join(missing)}")
        return []
    written = []
    drives = {}
    for r in rows:
        drives.setdefault(r["drive"], []).append(r)
    for drive, rs in drives.items():
        written.append(plot_design_drive(design_dir, drive, rs, summary))
    confirm_path = os.path.join(design_dir, "confirm.csv")
    if os.path.exists(confirm_path):
        written.append(plot_design_confirm(design_dir, read_rows(confirm_path), rows, summary))
    else:
        skip("figures/confirm.png", "no confirm.csv (no candidate confirmed by DEM)")
    return [w for w in written if w]


def steady_label(summary):
    """The steady interval (measure.steady_start to the end: profile, window rates) in words."""
    steady = summary.get("steady_interval", {})
    return f"steady interval t = {steady.get('start', 0):g}-{steady.get('end', 0):g} s"


def plot_profile(run_dir, summary, config):
    prof = read_csv(os.path.join(run_dir, "profile.csv"))
    x_mm = [1e3 * x for x in prof["x_center"]]
    width_mm = 1e3 * (prof["x_hi"][0] - prof["x_lo"][0])
    double = summary.get("geometry", {}).get("kind") == "double"
    fig, (ax, axl) = plt.subplots(1, 2, figsize=(10, 4.4))
    for a, log in ((ax, False), (axl, True)):
        a.bar(x_mm, prof["fraction"], width=0.9 * width_mm, yerr=prof["fraction_stderr"],
              color="#4477aa", ecolor="k", capsize=2, label=f"mean over the {steady_label(summary)}")
        a.axhline(1.0 / len(x_mm), color="gray", ls="--", lw=1, label="uniform")
        a.set_xlabel("x from the cool end [mm]  (piston at x = L)")
        a.set_ylabel("fraction of particles per slab")
        if log:
            a.set_yscale("log")
            a.set_title("log scale: a straight line is exponential", fontsize="medium")
        else:
            a.set_title("linear scale", fontsize="medium")
        a.legend(fontsize="small")
    what = ("Density profile of both compartments together (along x; $N_1$ and $N_2$ are not told apart)"
            if double else "Density profile")
    fig.suptitle(f"{what}\n{config_caption(config)}", fontsize="medium")
    fig.tight_layout()
    return save(fig, run_dir, "profile.png")


def plot_energy(run_dir, ts, config):
    need = ["kinetic_translational", "kinetic_rotational", "elastic", "work_by_walls", "dissipated",
            "energy_balance_drift"]
    missing = [c for c in need if c not in ts]
    if missing:
        skip("energy.png", f"timeseries.csv has no column {', '.join(missing)}")
        return None
    if not ts["t"]:
        skip("energy.png", "timeseries.csv has no rows")
        return None
    t = ts["t"]
    potential = ts.get("potential_gravity", [0.0] * len(t))
    initial = ts["kinetic_translational"][0] + ts["kinetic_rotational"][0] + ts["elastic"][0] + potential[0]
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 8.5), sharex=True)
    a1.plot(t, ts["kinetic_translational"], label="kinetic (translation)")
    a1.plot(t, ts["kinetic_rotational"], label="kinetic (rotation)")
    # Elastic energy is stored only while particles touch: row by row it is a train of spikes
    # between zeros, unreadable on a log axis, so its running mean is drawn instead.
    elastic = running_mean(t, ts["elastic"], ELASTIC_MEAN_WINDOW)
    a1.plot(t, [e if e > 0 else float("nan") for e in elastic],
            label=f"elastic in contacts (running mean over {ELASTIC_MEAN_WINDOW:g} s)")
    if any(potential):
        a1.plot(t, potential, label="gravitational potential")
    a1.set_ylabel("energy [J]")
    a1.set_yscale("log")
    a1.set_title("Energy of the particles E(t)", fontsize="medium")
    a1.legend(fontsize="small")

    a2.plot(t, ts["work_by_walls"], label="W: work done by the walls")
    a2.plot(t, ts["dissipated"], label="D: dissipated in contacts")
    a2.plot(t, [initial + w for w in ts["work_by_walls"]], color="#228833", ls="--", lw=1,
            label=f"W + E(0), E(0) = {initial:.3g} J: D exceeds W by the energy the gas lost")
    a2.plot(t, ts["energy_balance_drift"], color="#cc3311",
            label="balance drift E(t) - E(0) - (W - D): the integration error, ideally 0")
    a2.set_ylabel("cumulative energy [J]")
    a2.set_title("Energy books: E(t) - E(0) = W - D", fontsize="medium")
    a2.legend(fontsize="small", loc="upper left")

    a2.set_xlabel("t [s]")
    a1.tick_params(labelbottom=True)
    if t[-1] > t[0]:
        a2.set_xlim(t[0], t[-1])
    fig.suptitle(f"Energy budget\n{config_caption(config)}", fontsize="medium")
    fig.tight_layout()
    return save(fig, run_dir, "energy.png")


def plot_eps1(run_dir, summary, ts, config):
    if "eps_1" not in ts:
        skip("eps1.png", "timeseries.csv has no column eps_1")
        return None
    if not ts["t"]:
        skip("eps1.png", "timeseries.csv has no rows")
        return None
    t, eps1 = ts["t"], ts["eps_1"]
    seg = summary.get("segregation")
    fig, ax = plt.subplots(figsize=(8, 4.8))
    if seg and seg.get("steady_start") is not None:
        # Where eps is averaged (the last quarter), not the steady interval of profile.png.
        ax.axvspan(seg["steady_start"], t[-1], color="0.92",
                   label=f"eps interval t = {seg['steady_start']:.3g}-{t[-1]:.3g} s (the last quarter)")
    ax.axhline(0.0, color="gray", lw=0.8)
    ax.plot(t, [abs(e) for e in eps1], color="#4477aa", alpha=0.3, lw=1, label="$|\\varepsilon_1|$")
    ax.plot(t, eps1, color="#223355", lw=1.2, label="$\\varepsilon_1 = (N_1 - N/2)/N$")
    verdict = ""
    level = 0.0  # the line drawn: eps, or for an undecided run the raw mean |eps_1|
    if seg:
        eps = seg.get("eps")
        verdict = seg.get("verdict") or ("segregated" if seg.get("segregated") else "no segregation")
        if seg.get("still_changing"):
            verdict += " (still changing at the end: eps is a lower bound)"
        if eps is not None:
            level, what = eps, f"$\\varepsilon$ = {eps:.3g}, mean $|\\varepsilon_1|$ over the eps interval"
        elif seg.get("eps_raw") is not None:
            level = seg["eps_raw"]
            what = f"mean $|\\varepsilon_1|$ = {level:.3g} over the eps interval (no eps: {verdict})"
        else:
            what = None
        for sign in (1.0, -1.0):
            if what:
                ax.axhline(sign * level, color="#cc3311", ls="--", lw=1, label=what if sign > 0 else None)
        if seg.get("tau") is not None:
            ax.axvline(seg["tau"], color="#228833", ls=":", lw=1.5, label=f"$\\tau$ = {seg['tau']:.3g} s")
    # |eps_1| <= 1/2; zoom in on small imbalances so that the steady level is readable.
    top = max([abs(e) for e in eps1] + [level])
    lim = min(0.52, max(0.05, 1.25 * top))
    ax.set_ylim(-lim, lim)
    if t[-1] > t[0]:
        ax.set_xlim(t[0], t[-1])
    ax.set_xlabel("t [s]")
    ax.set_ylabel("$\\varepsilon_1$")
    ax.set_title(f"Segregation{': ' + verdict if verdict else ''}\n{config_caption(config)}", fontsize="medium")
    ax.legend(loc="upper left", fontsize="small")
    fig.tight_layout()
    return save(fig, run_dir, "eps1.png")


def running_mean(t, values, window):
    """Centred mean over `window` seconds (in rows: the typical row spacing), shorter at the ends."""
    if len(t) < 2:
        return list(values)
    steps = sorted(b - a for a, b in zip(t, t[1:]))
    spacing = steps[len(steps) // 2]
    half = max(0, int(round(0.5 * window / spacing))) if spacing > 0 else 0
    prefix = [0.0]
    for v in values:
        prefix.append(prefix[-1] + v)
    out = []
    for i in range(len(values)):
        lo, hi = max(0, i - half), min(len(values), i + half + 1)
        out.append((prefix[hi] - prefix[lo]) / (hi - lo))
    return out


def plot_fluxes(run_dir, summary, ts, config):
    missing = [c for c in ("flux_12", "flux_21") if c not in ts]
    if missing:
        skip("fluxes.png", f"timeseries.csv has no column {', '.join(missing)}")
        return None
    if not ts["t"]:
        skip("fluxes.png", "timeseries.csv has no rows")
        return None
    t = ts["t"]
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for col, color, label in (("flux_12", "#cc3311", "1 $\\to$ 2"), ("flux_21", "#0044aa", "2 $\\to$ 1")):
        ax.plot(t, ts[col], ".", color=color, ms=3, alpha=0.5, label=f"flux {label}")
        ax.plot(t, running_mean(t, ts[col], FLUX_MEAN_WINDOW), "-", color=color, lw=1.8,
                label=f"{label}, running mean over {FLUX_MEAN_WINDOW:g} s")
    if t[-1] > t[0]:
        ax.set_xlim(t[0], t[-1])
    ax.set_ylim(bottom=0)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("particles through the window per second [1/s]")
    ax.set_title(f"Window fluxes\n{config_caption(config)}", fontsize="medium")
    ax.legend(loc="upper right", fontsize="small")
    fig.tight_layout()
    return save(fig, run_dir, "fluxes.png")


def compartment_boundary(geo):
    """The y at which a double cell's compartments meet (summary.json geometry): the divider's
    mid-plane, W + thickness / 2; compartment 1 below, 2 above."""
    return geo["width"] + 0.5 * geo.get("divider_thickness", 0.0)


def read_snapshot_index(path):
    with open(path, newline="") as f:
        return [(float(r["time"]), r["file"]) for r in csv.DictReader(f)]


def read_vtk_blocks(path):
    """The point data of granseg's legacy VTK file: {"points": [[x, y, z], ...], and per
    SCALARS or VECTORS block its name: a list of values or of 3-vectors} (radius, velocity,
    angular_velocity); values may wrap over lines."""
    with open(path) as f:
        lines = f.read().splitlines()

    def values_after(k, count):
        vals = []
        while len(vals) < count:
            k += 1
            if k >= len(lines):
                raise ValueError(f"{path}: file ends inside a data block")
            vals.extend(float(v) for v in lines[k].split())
        return vals

    blocks = {}
    for k, line in enumerate(lines):
        words = line.split()
        if not words:
            continue
        if words[0] == "POINTS":
            n = int(words[1])
            flat = values_after(k, 3 * n)
            blocks["points"] = [flat[3 * i:3 * i + 3] for i in range(n)]
        elif words[0] in ("SCALARS", "VECTORS") and len(words) > 1:
            if "points" not in blocks:
                raise ValueError(f"{path}: a {words[0]} block before POINTS")
            n = len(blocks["points"])
            if words[0] == "SCALARS":
                start = k + 1 if k + 1 < len(lines) and lines[k + 1].startswith("LOOKUP_TABLE") else k
                blocks[words[1]] = values_after(start, n)
            else:
                flat = values_after(k, 3 * n)
                blocks[words[1]] = [flat[3 * i:3 * i + 3] for i in range(n)]
    if "points" not in blocks:
        raise ValueError(f"{path}: no POINTS block")
    return blocks


def read_vtk_particles(path):
    """Centres and radii (None without a radius block) from granseg's legacy VTK file."""
    blocks = read_vtk_blocks(path)
    return blocks["points"], blocks.get("radius")


def pick_snapshots(index, count=4):
    """The snapshots nearest to evenly spaced times from the first to the last, each once."""
    t0, t1 = index[0][0], index[-1][0]
    chosen = []
    for k in range(count):
        target = t0 + (t1 - t0) * k / (count - 1)
        best = min(index, key=lambda row: abs(row[0] - target))
        if best not in chosen:
            chosen.append(best)
    return chosen


def plot_topview(run_dir, summary, config):
    geo = summary.get("geometry", {})
    need = ["length", "width", "window_center", "window_width"]
    if geo.get("kind") != "double" or any(k not in geo for k in need):
        skip("topview.png", "summary.json has no double-cell geometry")
        return None
    index_path = os.path.join(run_dir, "snapshots", "snapshot_index.csv")
    if not os.path.exists(index_path):
        skip("topview.png", "no snapshots/snapshot_index.csv (snapshots were not written)")
        return None
    index = [row for row in read_snapshot_index(index_path) if os.path.exists(os.path.join(run_dir, row[1]))]
    if not index:
        skip("topview.png", "the snapshot files listed in snapshot_index.csv are missing")
        return None
    L, W = 1e3 * geo["length"], 1e3 * geo["width"]
    D = 1e3 * geo.get("divider_thickness", 0.0)
    mid = 1e3 * compartment_boundary(geo)
    x_lo = 1e3 * (geo["window_center"] - 0.5 * geo["window_width"])
    x_hi = 1e3 * (geo["window_center"] + 0.5 * geo["window_width"])
    chosen = pick_snapshots(index)
    panel_w = 4.0
    panel_h = min(8.0, max(1.5, panel_w * (2.0 * W + D) / L)) + 0.9
    fig, axes = plt.subplots(1, len(chosen), figsize=(panel_w * len(chosen), panel_h), squeeze=False)
    for ax, (t, rel) in zip(axes[0], chosen):
        points, radius = read_vtk_particles(os.path.join(run_dir, rel))
        r_default = summary.get("radius", 0.5e-3)
        radii = radius if radius is not None else [r_default] * len(points)
        # Colour by compartment so that the imbalance is visible at a glance.
        n1 = sum(1 for p in points if 1e3 * p[1] < mid)
        circles = [Circle((1e3 * p[0], 1e3 * p[1]), 1e3 * r) for p, r in zip(points, radii)]
        colors = ["#cc3311" if 1e3 * p[1] < mid else "#0044aa" for p in points]
        ax.add_collection(PatchCollection(circles, facecolors=colors, edgecolors="none", alpha=0.8))
        ax.add_patch(Rectangle((0, 0), L, 2 * W + D, fill=False, ec="k", lw=1.2))
        # The divider: solid plate with the window as a gap (a band where it has a thickness).
        if D > 0:
            ax.add_patch(Rectangle((0, W), x_lo, D, fc="k", ec="none"))
            ax.add_patch(Rectangle((x_hi, W), L - x_hi, D, fc="k", ec="none"))
        else:
            ax.plot([0, x_lo], [W, W], color="k", lw=3, solid_capstyle="butt")
            ax.plot([x_hi, L], [W, W], color="k", lw=3, solid_capstyle="butt")
        ax.set_xlim(-0.03 * L, 1.03 * L)
        ax.set_ylim(-0.03 * (2 * W + D), 1.03 * (2 * W + D))
        ax.set_aspect("equal")
        ax.set_title(f"t = {t:.3g} s\n$N_1$ = {n1}, $N_2$ = {len(points) - n1}", fontsize="medium")
        ax.set_xlabel("x [mm] (driven pistons at x = L)")
    axes[0][0].set_ylabel("y [mm] (1: y < W, 2: y > W)" if D == 0 else "y [mm] (1: y < W, 2: y > W + D)")
    fig.suptitle(f"Top view, {config_caption(config)}", fontsize="medium")
    fig.tight_layout()
    return save(fig, run_dir, "topview.png")


def is_double_cell(summary, ts):
    return summary.get("geometry", {}).get("kind") == "double" or (ts is not None and "eps_1" in ts)


def main(argv):
    model_dir = None
    if len(argv) == 4 and argv[2] == "--model":
        model_dir = argv[3]
    elif len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return USAGE_ERROR
    run_dir = argv[1]
    if is_design_dir(run_dir):
        for w in plot_design(run_dir):
            print(f"granseg plot: wrote {w}")
        return 0
    if os.path.exists(os.path.join(run_dir, "points.csv")) and os.path.exists(os.path.join(run_dir, "sweep.toml")):
        written = [plot_sweep(run_dir, model_dir)]
        if os.path.exists(os.path.join(run_dir, "flux", "index.csv")):
            written.append(plot_flux_groups(run_dir))
        for w in filter(None, written):
            print(f"granseg plot: wrote {w}")
        return 0
    if os.path.exists(os.path.join(run_dir, "model_config.json")):
        for w in plot_model(run_dir):
            print(f"granseg plot: wrote {w}")
        return 0
    if os.path.exists(os.path.join(run_dir, "flux.csv")) and not os.path.exists(os.path.join(run_dir, "summary.json")):
        print(f"granseg plot: wrote {plot_flux_scan(run_dir)}")
        return 0
    summary_path = os.path.join(run_dir, "summary.json")
    if not os.path.exists(summary_path):
        print(f"granseg plot: {run_dir} has no summary.json (not a finished run directory)", file=sys.stderr)
        return USAGE_ERROR
    with open(summary_path) as f:
        summary = json.load(f)
    written = []
    config = read_toml(os.path.join(run_dir, "config.toml"))
    if os.path.exists(os.path.join(run_dir, "profile.csv")):
        written.append(plot_profile(run_dir, summary, config))
    ts_path = os.path.join(run_dir, "timeseries.csv")
    ts = read_csv(ts_path) if os.path.exists(ts_path) else None
    if ts is None:
        skip("energy.png", "no timeseries.csv")
    else:
        written.append(plot_energy(run_dir, ts, config))
    if is_double_cell(summary, ts):
        if ts is None:
            skip("eps1.png and fluxes.png", "no timeseries.csv")
        else:
            written.append(plot_eps1(run_dir, summary, ts, config))
            written.append(plot_fluxes(run_dir, summary, ts, config))
        written.append(plot_topview(run_dir, summary, config))
    for w in filter(None, written):
        print(f"granseg plot: wrote {w}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
