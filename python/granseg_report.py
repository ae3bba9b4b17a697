#!/usr/bin/env python3
"""The reproduction report of a `granseg reproduce` directory.

    /usr/bin/python3 python/granseg_report.py DIR     (granseg reproduce calls it)

Reads DIR/reproduce.json and each study's tables (results.csv, points.csv, flux.csv, the flux
model's bifurcation.csv) and run directories (summary.json, profile.csv, timeseries.csv), which
granseg wrote; it computes no physical quantity of its own beyond fits to those numbers (the
decay length of a profile, the exponent of 1/tau against Gamma). Writes:
  DIR/figures/*.png   one figure per paper figure, drawn like the paper's
  DIR/report.md       the figures, and a table: each result of the paper (physics brief,
                      section 6), the value granseg measured with its uncertainty, a verdict
                      (agrees / differs / not resolved) and the likely reason where it differs.
A study that is missing (not run, --only) gives "not run" rows and no figure.
"""
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

COLORS = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#17becf"]
AGREES, DIFFERS, UNRESOLVED, NOT_RUN, INFO = "agrees", "differs", "not resolved", "not run", "measured"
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
        self.ok = os.path.exists(os.path.join(self.dir, "results.csv"))
        self.points, self.stats, self.runs = [], {}, {}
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

    def eps(self, point):
        """(mean, standard error over seeds or the run's own fluctuation, segregated fraction,
        any still changing, runs)."""
        s = self.stats[point]
        runs = self.runs.get(point, [])
        err = number(s["eps_stderr"])
        if err is None and runs:
            err = runs[0]["summary"]["segregation"]["eps_fluctuation"]
        changing = any(r["summary"]["segregation"]["still_changing"] for r in runs)
        return number(s["eps_mean"]), err, number(s["segregated_fraction"]), changing, len(runs)

    def tau(self, point):
        s = self.stats[point]
        return number(s["tau_mean"]), number(s["tau_stderr"]), int(s["tau_runs"] or 0)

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


def running_mean(t, y, window):
    if len(t) < 2:
        return list(y)
    dt = (t[-1] - t[0]) / (len(t) - 1)
    k = max(1, int(round(window / dt)))
    out, acc = [], 0.0
    for i, v in enumerate(y):
        acc += v
        if i >= k:
            acc -= y[i - k]
        out.append(acc / min(i + 1, k))
    return out


def fmt(v, err=None, digits=3):
    if v is None:
        return "–"
    if err is None or err == 0:
        return f"{v:.{digits}g}"
    return f"{v:.{digits}g} ± {err:.2g}"


def save(fig, root, name):
    os.makedirs(os.path.join(root, "figures"), exist_ok=True)
    path = os.path.join(root, "figures", name)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return os.path.join("figures", name)


def linear_fit(x, y):
    n = len(x)
    mx, my = sum(x) / n, sum(y) / n
    sxx = sum((a - mx) ** 2 for a in x)
    sxy = sum((a - mx) * (b - my) for a, b in zip(x, y))
    slope = sxy / sxx
    ss_res = sum((b - (my + slope * (a - mx))) ** 2 for a, b in zip(x, y))
    ss_tot = sum((b - my) ** 2 for b in y)
    return slope, my - slope * mx, 1.0 - ss_res / ss_tot if ss_tot > 0 else 1.0


class Report:
    def __init__(self, root):
        self.root = root
        with open(os.path.join(root, "reproduce.json")) as f:
            self.manifest = json.load(f)
        self.quick = self.manifest["mode"] == "quick"
        self.rows, self.figures, self.notes = [], [], []

    def result(self, figure, claim, measured, verdict, reason=""):
        self.rows.append((figure, claim, measured, verdict, reason))

    def not_run(self, claims):
        for c in claims:
            self.result(*c, "–", NOT_RUN)

    def study(self, prefix):
        for s in self.manifest["studies"]:
            if s["name"].startswith(prefix):
                st = Study(self.root, s["name"])
                return st if st.ok else None
        return None

    def short(self, st, needed):
        """Why a study's runs are too short for a claim about times up to `needed` seconds."""
        d = st.duration()
        if d is not None and d < needed:
            return f"the runs last {d:.3g} s ({'quick mode' if self.quick else 'as configured'}), less than the {needed:.0f} s this needs"
        return ""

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
            mean = [sum(f[i] for f in fr) / k for i in range(len(fr[0]))]
            if k >= 2:
                err = [math.sqrt(sum((f[i] - mean[i]) ** 2 for f in fr) / (k - 1) / k) for i in range(len(mean))]
            else:
                err = runs[0]["summary"]["profile"]["fraction_stderr"]
            width = runs[0]["summary"]["profile"]["slab_width"]
            profiles[int(st.value(p["point"], "particles.count"))] = (mean, err, width, k)
        fig, ax = plt.subplots(figsize=(6, 4.5))
        for c, n in enumerate(sorted(profiles)):
            mean, err, width, k = profiles[n]
            x = [(i + 0.5) * width * 1e3 for i in range(len(mean))]
            ax.errorbar(x, mean, yerr=err, marker="o", ms=3, capsize=2, color=COLORS[c % len(COLORS)], label=f"N = {n}")
        ax.set_yscale("log")
        ax.set_xlabel("x [mm] (cool end at 0, piston at 80)")
        ax.set_ylabel("fraction of particles per slab")
        ax.set_title("Density profiles, single cell, f = 10 Hz, A = 3 mm (Fig. 4)")
        ax.legend()
        fig.tight_layout()
        self.figures.append(("Fig. 4: density profiles", save(fig, self.root, "fig4_profiles.png")))

        # The last slab holds the piston's stroke; the fits use the 19 slabs before it.
        if 500 in profiles:
            mean, err, _, _ = profiles[500]
            ratio = mean[0] / mean[18]
            v = AGREES if mean[0] < 0.10 else DIFFERS
            self.result(*claims[0], f"cool-end slab {fmt(mean[0], err[0])} (uniform: 0.05); first/19th slab {ratio:.2f}", v,
                        "" if v == AGREES else "already clustered at N = 500")
        else:
            self.result(*claims[0], "–", NOT_RUN)
        fits = []
        for n in sorted(profiles):
            if n < 1000:
                continue
            mean, _, width, _ = profiles[n]
            xs = [(i + 0.5) * width * 1e3 for i in range(19)]
            slope, _, r2 = linear_fit(xs, [math.log(m) for m in mean[:19]])
            fits.append((n, -1.0 / slope if slope < 0 else None, r2, slope))
        if fits:
            text = "; ".join(f"N = {n}: decay length {fmt(l)} mm, R² = {r2:.2f}" for n, l, r2, _ in fits)
            ok = all(s < 0 and r2 >= 0.9 for _, _, r2, s in fits)
            self.result(*claims[1], text + " (fit of ln fraction vs x, slabs 1-19)", AGREES if ok else DIFFERS,
                        "" if ok else "not exponential over the whole cell: a dense cluster at the cool end and a gas beyond it")
        else:
            self.result(*claims[1], "–", NOT_RUN)
        if 2000 in profiles:
            mean, err, _, _ = profiles[2000]
            v = AGREES if abs(mean[0] - 0.40) <= 0.10 else DIFFERS
            self.result(*claims[2], f"{100 * mean[0]:.1f} ± {100 * err[0]:.1f} % in the cool-end slab", v,
                        "" if v == AGREES else "the cluster is more (or less) compact than the paper's; contact stiffness and restitution are granseg's choices")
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
        ax.set_title("Flux function, single cell, f = 10 Hz, A = 3 mm (Fig. 6a)")
        ax.legend(fontsize="small")
        fig.tight_layout()
        self.figures.append(("Fig. 6a: flux function", save(fig, self.root, "fig6a_flux.png")))

        gas = {w: pts for w, pts in windows.items() if window_center(w) >= 15}
        verdicts = []
        for w, pts in sorted(gas.items(), key=lambda kv: window_center(kv[0])):
            k = max(range(len(pts)), key=lambda i: pts[i][1])
            peak, last = pts[k], pts[-1]
            drop = (peak[1] - last[1]) / math.hypot(peak[2], last[2]) if k < len(pts) - 1 else 0.0
            verdicts.append((w, peak, last, drop))
        text = "; ".join(f"{w}: peak {fmt(p[1], p[2])} /s at N = {p[0]:.0f}, {fmt(l[1], l[2])} at N = {l[0]:.0f}"
                         for w, p, l, _ in verdicts)
        ok = verdicts and all(d > 2 for *_, d in verdicts)
        self.result(*claims[0], text, AGREES if ok else DIFFERS,
                    "" if ok else "no significant fall after the maximum within the counts measured")
        if "x10mm" in windows:
            self.notes.append("The x10mm window (4-16 mm from the cool end) lies on the dense cluster: its collision "
                              "rate is not a gas flux there and is left out of the Fig. 6a verdicts.")
        peaks = [(window_center(w), p[1], p[2]) for w, p, _, _ in verdicts]
        if len(peaks) >= 2:
            decreasing = all(a[1] > b[1] for a, b in zip(peaks, peaks[1:]))
            ratio = peaks[-1][1] / peaks[0][1]
            text = ", ".join(f"x = {c:.0f} mm: {fmt(v, e)}" for c, v, e in peaks) + f" (farthest/nearest-to-piston ratio {1 / ratio:.2f})"
            if decreasing and ratio > 0.85:
                self.result(*claims[1], text, AGREES)
            elif decreasing:
                self.result(*claims[1], text, DIFFERS,
                            "same direction, but the dependence is strong, not slight: the window nearer the piston sees a hotter, thinner gas")
            else:
                self.result(*claims[1], text, DIFFERS, "peak rates not ordered by window position")
        return model_dir if os.path.exists(os.path.join(model_dir, "bifurcation.csv")) else None

    # -----------------------------------------------------------------------------------------
    def eps_panel(self, ax, st, points, label_of, title):
        for c, p in enumerate(points):
            runs = st.runs.get(p, [])
            if not runs:
                continue
            t, e = series(runs[0], "eps_1")
            if not t:
                continue
            ax.plot(t, running_mean(t, [abs(v) for v in e], 1.0), lw=0.8, color=COLORS[c % len(COLORS)],
                    label=label_of(p))
        ax.set_xlabel("t [s]")
        ax.set_ylabel("$|\\varepsilon_1(t)|$ (1 s mean, seed 1)")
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
        fig, (a, b) = plt.subplots(1, 2, figsize=(12, 4.5))
        self.eps_panel(a, st, pts, lambda p: f"N = {st.value(p, 'particles.count'):.0f}", "(a) $|\\varepsilon_1(t)|$")
        xs, ys, es = [], [], []
        rows = []
        for p in pts:
            n = st.value(p, "particles.count")
            e, err, seg, changing, k = st.eps(p)
            xs.append(n), ys.append(e), es.append(err or 0.0)
            rows.append((n, e, err, seg, changing))
        b.errorbar(xs, ys, yerr=es, marker="o", capsize=3, color=COLORS[0], label="DEM (mean ± s.e. over seeds)")
        brow = read_rows(os.path.join(model_dir, "bifurcation.csv")) if model_dir else []
        if model_dir:
            for kind, color in (("stable", "0.2"), ("unstable", "0.65")):
                mp = sorted((float(r["total_N"]), float(r["eps"])) for r in brow if r["stability"] == kind)
                b.plot([q[0] for q in mp], [q[1] for q in mp], ls="none", marker=".", ms=2, color=color,
                       label=f"flux model, {kind}")
            b.set_xlim(min(xs) - 100, max(xs) + 100)
        b.set_xlabel("N")
        b.set_ylabel("steady $\\varepsilon$")
        b.set_ylim(-0.01, 0.52)
        b.set_title("(b) steady $\\varepsilon$ vs N", fontsize="medium")
        b.legend(fontsize="small")
        fig.suptitle("Double cell, zero g, f = 10 Hz, A = 3 mm, window x_l = 20 mm (Fig. 9, 6b)")
        fig.tight_layout()
        self.figures.append(("Fig. 9 and 6b: eps versus N, DEM and flux model", save(fig, self.root, "fig9_eps_vs_N.png")))

        segregated = [n for n, e, err, seg, ch in rows if seg and seg >= 0.5]
        quiet = [n for n, e, err, seg, ch in rows if not seg or seg < 0.5]
        changing = [n for n, e, err, seg, ch in rows if ch and seg]
        text = ", ".join(f"N = {n:.0f}: {fmt(e, err)}{' (rising)' if ch and seg else ''}" for n, e, err, seg, ch in rows)
        if self.short(st, 300):
            # Near N_c the approach takes hundreds of seconds: a short run that has not
            # segregated says nothing about the onset.
            self.result(*claims[0], text, UNRESOLVED, self.short(st, 300))
        elif not segregated:
            self.result(*claims[0], text + "; none segregated", DIFFERS, "no run segregated")
        else:
            onset_lo = max([n for n in quiet if n < min(segregated)], default=None)
            onset = f"onset between N = {onset_lo:.0f} and {min(segregated):.0f}" if onset_lo else f"segregated from N = {min(segregated):.0f}"
            inside = 1000 <= min(segregated) <= 1300 and (onset_lo is None or onset_lo >= 900)
            if changing:
                self.result(*claims[0], f"{text}; {onset}", UNRESOLVED,
                            "eps still rising at the end of some runs; " + (self.short(st, 300) or "longer runs needed"))
            else:
                self.result(*claims[0], f"{text}; {onset}", AGREES if inside else DIFFERS,
                            "" if inside else "onset away from the paper's ~1100")
        if model_dir:
            with open(os.path.join(model_dir, "summary.json")) as f:
                msum = json.load(f)
            nc = msum.get("critical_total_N")
            diffs = []
            for n, e, err, seg, ch in rows:
                m = self.model_eps_at(brow, n)
                if m is not None and e is not None:
                    diffs.append((n, m, e, err or 0.0, ch and seg))
            text = f"model N_c = {fmt(nc)}; " + ", ".join(f"N = {n:.0f}: model {m:.3f}, DEM {fmt(e, err)}" for n, m, e, err, _ in diffs)
            if not diffs:
                self.result(*claims[1], text, NOT_RUN, "the model's table does not reach these N")
            elif any(ch for *_, ch in diffs) or self.short(st, 300):
                self.result(*claims[1], text, UNRESOLVED, "DEM eps not yet steady; " + (self.short(st, 300) or ""))
            else:
                worst = max(abs(m - e) - 2 * err for n, m, e, err, _ in diffs)
                self.result(*claims[1], text, AGREES if worst <= 0.05 else DIFFERS,
                            "" if worst <= 0.05 else "the mean-field model misses the cluster's effect on the window flux near N_c")
        else:
            self.result(*claims[1], "–", NOT_RUN, "no flux model (Fig. 6 study)")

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
        a.set_xlabel("t [s]")
        a.set_ylabel(f"$|\\varepsilon_1|$ ({SLIDING:.0f} s mean)")
        a.set_ylim(0, 0.52)
        a.set_title("(a) segregation $|\\varepsilon_1(t)|$ (Fig. 7)", fontsize="medium")
        a.legend(fontsize="small")
        t, f12 = series(runs[0], "flux_12")
        _, f21 = series(runs[0], "flux_21")
        if t:
            b.plot(t, running_mean(t, f12, 1.0), lw=0.8, color="#d62728", label="1 → 2")
            b.plot(t, running_mean(t, f21, 1.0), lw=0.8, color="#1f77b4", label="2 → 1")
        b.set_xlabel("t [s]")
        b.set_ylabel("flux through the window [1/s] (1 s mean)")
        b.set_title("(b) window fluxes, seed 1 (Fig. 8)", fontsize="medium")
        b.legend()
        fig.suptitle("SJ-10 case: N = 2400, f = 7 Hz, A = 2 mm (Γ = 0.39), zero g")
        fig.tight_layout()
        self.figures.append(("Fig. 7-8: SJ-10 case, segregation and window fluxes", save(fig, self.root, "fig8_sj10.png")))
        p = next(iter(st.runs))
        e, err, seg, changing, k = st.eps(p)
        tau, tau_err, tau_runs = st.tau(p)
        text = f"eps = {fmt(e, err)}, tau = {fmt(tau, tau_err)} s ({tau_runs} of {k} runs segregated)"
        if self.short(st, 200):
            self.result(*claim, text, UNRESOLVED, self.short(st, 200))
        elif not seg:
            self.result(*claim, text, DIFFERS, "no segregation within the run")
        else:
            ok = 100 <= tau <= 300 and not changing
            self.result(*claim, text, AGREES if ok else (UNRESOLVED if changing else DIFFERS),
                        "" if ok else ("still changing at the end" if changing else "waiting time outside 100-300 s"))

    # -----------------------------------------------------------------------------------------
    def fig10(self):
        claims = [("Fig. 10", "zero g: eps does not depend on Gamma"),
                  ("Fig. 10", "zero g: 1/tau about linear in Gamma at low Gamma, saturating; tau ~ 100 s for Gamma < 1, never below ~10 s"),
                  ("Fig. 10b", "with gravity: eps zero at low Gamma, nonzero at intermediate Gamma, zero again at high Gamma")]
        st, stg = self.study("fig10_"), self.study("fig10b")
        if not st and not stg:
            self.not_run(claims)
            return

        def gamma(s, p):
            return s.runs[p][0]["summary"]["drive"]["Gamma"]

        zero = sorted(st.runs, key=lambda p: gamma(st, p)) if st else []
        grav = sorted(stg.runs, key=lambda p: gamma(stg, p)) if stg else []
        fig, (a, b, c) = plt.subplots(1, 3, figsize=(15, 4.5))
        if st:
            self.eps_panel(a, st, zero, lambda p: f"Γ = {gamma(st, p):.2g}", "(a) zero g: $|\\varepsilon_1(t)|$")
        for s_, pts, color, label in ((st, zero, COLORS[0], "zero g"), (stg, grav, COLORS[1], "gravity")):
            if not pts:
                continue
            g = [gamma(s_, p) for p in pts]
            e = [s_.eps(p) for p in pts]
            b.errorbar(g, [x[0] for x in e], yerr=[x[1] or 0 for x in e], marker="o", capsize=3, color=color, label=label)
            t = [s_.tau(p) for p in pts]
            tg = [(gg, 1.0 / tt[0], (tt[1] or 0) / tt[0] ** 2) for gg, tt in zip(g, t) if tt[0]]
            if tg:
                c.errorbar([x[0] for x in tg], [x[1] for x in tg], yerr=[x[2] for x in tg], marker="o", capsize=3,
                           color=color, label=label)
        b.set_xscale("log")
        b.set_xlabel("Γ")
        b.set_ylabel("steady $\\varepsilon$")
        b.set_ylim(-0.01, 0.52)
        b.legend()
        b.set_title("(b) $\\varepsilon$ vs Γ", fontsize="medium")
        c.set_xscale("log")
        c.set_yscale("log")
        c.set_xlabel("Γ")
        c.set_ylabel("1/τ [1/s]")
        c.legend()
        c.set_title("(b) 1/τ vs Γ (segregated runs)", fontsize="medium")
        fig.suptitle("Double cell, N = 2400, A = 3 mm, f varied (Fig. 10)")
        fig.tight_layout()
        self.figures.append(("Fig. 10: eps and tau versus Gamma", save(fig, self.root, "fig10_gamma.png")))

        ze = [(gamma(st, p),) + st.eps(p) for p in zero]
        text = ", ".join(f"Γ = {g:.2g}: {fmt(e, err)}{' (rising)' if ch and seg else ''}" for g, e, err, seg, ch, k in ze)
        seg_e = [(e, err or 0) for g, e, err, seg, ch, k in ze if seg and seg >= 0.5]
        changing = any(ch and seg for g, e, err, seg, ch, k in ze)
        if not st:
            self.result(*claims[0], "–", NOT_RUN)
        elif len(seg_e) < 2:
            self.result(*claims[0], text, UNRESOLVED, self.short(st, 200) or "fewer than two segregated Gamma values")
        else:
            spread = max(e for e, _ in seg_e) - min(e for e, _ in seg_e)
            tol = 0.05 + 2 * max(err for _, err in seg_e)
            v = AGREES if spread <= tol else (UNRESOLVED if changing else DIFFERS)
            self.result(*claims[0], f"{text}; spread {spread:.3f}", v,
                        "" if v == AGREES else ("eps still rising in some runs" if changing else "eps varies with Gamma"))
        taus = [(gamma(st, p),) + st.tau(p) for p in zero]
        taus = [(g, t, e) for g, t, e, n in taus if t]
        if len(taus) >= 2:
            slope, _, _ = linear_fit([math.log(g) for g, _, _ in taus], [-math.log(t) for _, t, _ in taus])
            text = ", ".join(f"Γ = {g:.2g}: tau {fmt(t, e)} s" for g, t, e in taus)
            text += f"; 1/tau ∝ Γ^{slope:.2f} (paper: ~Γ^1 at low Γ; zero-g scaling of the equations, brief §7: Γ^0.5)"
            low = [t for g, t, _ in taus if g < 1]
            ok = min(t for _, t, _ in taus) >= 5 and (not low or all(30 <= t <= 300 for t in low))
            reason = (self.short(st, 200) or "eps still rising") if changing else ""
            self.result(*claims[1], text, UNRESOLVED if reason else (AGREES if ok else DIFFERS), reason)
        else:
            self.result(*claims[1], "fewer than two Gamma values with a waiting time", UNRESOLVED if st else NOT_RUN,
                        (self.short(st, 200) or "not enough segregated runs") if st else "")
        ge = [(gamma(stg, p),) + stg.eps(p) for p in grav]
        if ge:
            text = ", ".join(f"Γ = {g:.2g}: {fmt(e, err)}{'' if seg else ' (none)'}" for g, e, err, seg, ch, k in ge)
            flags = [bool(seg and seg >= 0.5) for g, e, err, seg, ch, k in ge]
            pattern = len(flags) >= 3 and not flags[0] and not flags[-1] and any(flags[1:-1])
            if len(flags) < 3:
                self.result(*claims[2], text, UNRESOLVED, "fewer than three Gamma values with gravity")
            else:
                self.result(*claims[2], text, AGREES if pattern else DIFFERS,
                            "" if pattern else "segregation not confined to intermediate Gamma")
        else:
            self.result(*claims[2], "–", NOT_RUN)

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
            cv = curve(st)
            b.errorbar([x[0] for x in cv], [x[1] for x in cv], yerr=[x[2] or 0 for x in cv], marker="o", capsize=3,
                       color=color, label=f"$\\varepsilon$, {label}")
        if zero:
            cv = [x for x in curve(zero) if x[6]]
            if cv:
                bt = b.twinx()
                bt.errorbar([x[0] for x in cv], [x[6] for x in cv], yerr=[x[7] or 0 for x in cv], marker="^",
                            capsize=3, color="#ff7f0e", label="τ, zero g")
                bt.set_ylabel("τ [s]")
                bt.set_ylim(bottom=0)
                bt.legend(loc="upper right", fontsize="small")
        b.set_xlabel("window position x_l [mm] (L = x_l + 60 mm)")
        b.set_ylabel("steady $\\varepsilon$")
        b.set_ylim(-0.01, 0.52)
        b.legend(loc="upper left", fontsize="small")
        b.set_title("(b) $\\varepsilon$ and τ vs x_l (Fig. 11b, 12)", fontsize="medium")
        fig.suptitle("Double cell, N = 2400, f = 20 Hz, A = 3 mm (Γ = 4.83)")
        fig.tight_layout()
        self.figures.append(("Fig. 11-12: window position", save(fig, self.root, "fig11_12_window.png")))
        if zero:
            cv = curve(zero)
            text = ", ".join(f"x_l = {x:.0f} mm: {fmt(e, err)}{' (rising)' if ch and seg else ''}"
                             for x, e, err, seg, ch, k, *_ in cv)
            changing = any(ch and seg for x, e, err, seg, ch, k, *_ in cv)
            first, last = cv[0], cv[-1]
            if changing:
                self.result(*claims[0], text, UNRESOLVED, "eps still rising; " + (self.short(zero, 150) or ""))
            else:
                ok = first[1] > last[1] and abs(first[1] - 0.44) <= 0.08 and abs(last[1] - 0.36) <= 0.08
                self.result(*claims[0], text, AGREES if ok else DIFFERS,
                            "" if ok else "different values or trend; N (2400) is granseg's choice, the paper gives none")
            tv = [(x, t, te) for x, *_, t, te, tn in cv if t]
            if len(tv) >= 2 and not changing:
                ok = tv[0][1] > tv[-1][1]
                self.result(*claims[1], ", ".join(f"x_l = {x:.0f} mm: {fmt(t, te)} s" for x, t, te in tv),
                            AGREES if ok else DIFFERS, "" if ok else "tau does not fall with x_l")
            else:
                self.result(*claims[1], ", ".join(f"x_l = {x:.0f} mm: {fmt(t, te)} s" for x, t, te in tv) or "–",
                            UNRESOLVED, self.short(zero, 150) or "not enough steady segregated runs")
        if zero and grav:
            cz, cg = curve(zero), curve(grav)
            rz = max(x[1] for x in cz) - min(x[1] for x in cz)
            rg = max(x[1] for x in cg) - min(x[1] for x in cg)
            text = (f"eps range over x_l: {rz:.3f} zero g, {rg:.3f} gravity; gravity: "
                    + ", ".join(f"x_l = {x:.0f} mm: {fmt(e, err)}" for x, e, err, *_ in cg))
            changing = any(x[4] and x[3] for x in cz + cg)
            self.result(*claims[2], text, UNRESOLVED if changing else (AGREES if rg > rz else DIFFERS),
                        ("runs not steady; " + (self.short(grav, 150) or "")) if changing else
                        ("" if rg > rz else "the position matters less with gravity here"))
            self.notes.append("In the brief's window-position geometry (L = x_l + 60 mm) the window stays 60 mm from "
                              "the driven piston, so the paper's 'the window near the driven piston' (with gravity) "
                              "can only be read here as 'far from the cool end'.")
        else:
            self.result(*claims[2], "–", NOT_RUN)

    # -----------------------------------------------------------------------------------------
    def sensitivity(self):
        st = self.study("sensitivity")
        if not st:
            self.result("Sensitivity", "eps and tau of the SJ-10 case against k and dt", "–", NOT_RUN)
            return
        lines = []
        for p in st.points:
            if p["point"] not in st.runs:
                continue
            v = p["values"]
            e, err, seg, ch, k = st.eps(p["point"])
            tau, _, _ = st.tau(p["point"])
            lines.append(f"k = {float(v['contact.particle.stiffness']):.0e} N/m, dt = t_c × {v['run.dt_fraction']}: "
                         f"eps {fmt(e, err)}{' (rising)' if ch and seg else ''}, " + (f"tau {fmt(tau)} s" if tau else "no tau"))
        self.result("Sensitivity", "eps and tau of the SJ-10 case against the contact stiffness and dt (not in the paper)",
                    "; ".join(lines), UNRESOLVED if self.short(st, 200) else INFO, self.short(st, 200))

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
        if self.quick:
            out += ["**Quick mode**: runs of 10-30 s and one seed, to check the whole chain in under 30 minutes on",
                    "2 cores. Most of the paper's results concern waiting times of 50-300 s and need `--full`;",
                    "those rows say *not resolved* rather than guess. Error bars with one seed are the run's own",
                    "fluctuation (eps) or block errors (profiles, rates).", ""]
        out += ["| figure | the paper reports | granseg measured | verdict | likely reason where it differs |",
                "|---|---|---|---|---|"]
        for fig_, claim, measured, verdict, reason in self.rows:
            out.append(f"| {fig_} | {claim} | {measured} | **{verdict}** | {reason} |")
        out.append("")
        for n in self.notes:
            out += [f"- {n}"]
        out.append("")
        for title, path in self.figures:
            out += [f"## {title}", "", f"![{title}]({path})", ""]
        with open(os.path.join(self.root, "report.md"), "w") as f:
            f.write("\n".join(out))


def window_center(name):
    digits = "".join(ch for ch in name if ch.isdigit() or ch == ".")
    return float(digits) if digits else 0.0


def main(argv):
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    r = Report(argv[1])
    r.fig4()
    model_dir = r.fig6()
    r.fig8()
    r.fig9(model_dir)
    r.fig10()
    r.fig11_12()
    r.sensitivity()
    r.write()
    print(f"granseg report: wrote {os.path.join(argv[1], 'report.md')} ({len(r.rows)} results, {len(r.figures)} figures)",
          file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
