#!/usr/bin/env python3
"""How soon a double cell segregates, as a distribution over seeds.

    /usr/bin/python3 python/granseg_development.py SWEEP_DIR [--by T] [--csv OUT] [--plot PNG]

Near the critical N the even state is metastable and the time to leave it is random, so one
run's development time says little. This reads a sweep's results.csv (every finished run's
time_to_eps_0.1/0.2/0.3: the first time the centred 5 s mean of |eps_1| reaches the level,
empty when not within the run) and prints, per point and level, a Markdown table of:
  - each seed's time, sorted; '>T' for a seed that did not reach the level (censored at the
    last time the centred mean covers, the run's end - 2.5 s: the level is not reached *yet*,
    not never);
  - the fraction of seeds that reached it by time T (--by, default 176 s: the SJ-10 flight's
    snapshot of fully developed segregation, paper Fig. 7d), with its 68 % Wilson interval
    (binomial; every run covers T, or the fraction is not given);
  - the median time: the middle of the sorted times when more than half reached the level
    (with every run censored at the same time, the Kaplan-Meier median is the sample median),
    else '>T' with T the earliest censoring time.
With --plot, a figure of every run's centred 5 s mean of |eps_1| against t (from its
timeseries.csv), the levels and the time T marked.
"""
import argparse
import csv
import math
import sys

LEVELS = ["0.1", "0.2", "0.3"]
CENTRED_HALF_WINDOW = 2.5  # the centred 5 s mean covers up to 2.5 s before the run's end


def wilson(k, n, z=1.0):
    """Wilson score interval of a binomial proportion k/n at z standard deviations."""
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return max(0.0, centre - half), min(1.0, centre + half)


def summarize(times, ends, by):
    """times: a level's time per seed (None: not reached); ends: each run's simulated time."""
    n = len(times)
    censor = [e - CENTRED_HALF_WINDOW for e in ends]
    reached = sorted(t for t in times if t is not None)
    out = {"n": n, "reached": len(reached)}
    if all(c >= by for c in censor):
        k = sum(1 for t in times if t is not None and t <= by)
        lo, hi = wilson(k, n)
        out.update(by_count=k, by_fraction=k / n, by_lo=lo, by_hi=hi)
    if 2 * len(reached) > n:
        m = n // 2
        out["median"] = reached[m] if n % 2 else 0.5 * (reached[m - 1] + reached[m])
    else:
        out["median_bound"] = min(censor)
    out["sorted"] = reached + [None] * (n - len(reached))
    out["censor"] = min(censor)
    return out


def centred_mean(t, values, window=5.0):
    """Mean of values over [t - window/2, t + window/2] at each row, the window shrunk
    symmetrically near the start and the curve stopped window/2 before the end (as granseg's
    development times use it)."""
    import numpy as np
    t, v = np.asarray(t, float), np.asarray(values, float)
    c = np.concatenate([[0.0], np.cumsum(v)])
    half = np.minimum(0.5 * window, t - t[0])
    lo = np.searchsorted(t, t - half, side="left")
    hi = np.searchsorted(t, t + half, side="right")
    keep = t <= t[-1] - 0.5 * window
    return t[keep], ((c[hi] - c[lo]) / (hi - lo))[keep]


def plot_runs(sweep_dir, rows, by, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(8, 4.8))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    several = len({x["point"] for x in rows}) > 1
    for k, r in enumerate(sorted(rows, key=lambda r: (r["point"], int(r["seed"])))):
        ts = f"{sweep_dir}/runs/{r['point']}/s{r['seed']}/timeseries.csv"
        try:
            with open(ts) as f:
                data = list(csv.DictReader(f))
        except OSError:
            continue
        t, m = centred_mean([float(d["t"]) for d in data], [abs(float(d["eps_1"])) for d in data])
        label = f"seed {r['seed']}" + (f" ({r['point']})" if several else "")
        ax.plot(t, m, lw=1.2, color=colors[k % len(colors)], label=label)
    for level in LEVELS:
        ax.axhline(float(level), color="0.6", ls=":", lw=1)
    ax.axvline(by, color="#cc3311", ls="--", lw=1.2, label=f"t = {by:g} s")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("$|\\varepsilon_1|$, centred 5 s mean")
    ax.set_ylim(0, 0.5)
    ax.set_xlim(left=0)
    ax.legend(fontsize="small", ncol=2, loc="upper left")
    ax.set_title(f"Development of the segregation over seeds ({len(rows)} runs; dotted: the levels 0.1, 0.2, 0.3)",
                 fontsize="medium")
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    print(f"granseg_development: wrote {path}")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("sweep_dir")
    p.add_argument("--by", type=float, default=176.0, help="time for the fraction developed (default 176 s)")
    p.add_argument("--csv", help="write the per-level summary here")
    p.add_argument("--plot", help="write the figure of every run's |eps_1|(t) here (PNG)")
    a = p.parse_args(argv)
    try:
        with open(f"{a.sweep_dir}/results.csv") as f:
            rows = [r for r in csv.DictReader(f) if r.get("simulated_time")]
    except OSError as e:
        print(f"granseg_development: {e}", file=sys.stderr)
        return 2
    if not rows:
        print("granseg_development: no finished runs in results.csv", file=sys.stderr)
        return 1
    points = {}
    for r in rows:
        points.setdefault(r["point"], []).append(r)
    table = []
    for point, runs in points.items():
        ends = [float(r["simulated_time"]) for r in runs]
        print(f"\n{point}: {len(runs)} runs (seeds {', '.join(r['seed'] for r in runs)}), "
              f"{min(ends):g}-{max(ends):g} s")
        print(f"\n| level | reached | times (s), sorted | by {a.by:g} s | median (s) |")
        print("|---|---|---|---|---|")
        for level in LEVELS:
            col = f"time_to_eps_{level}"
            times = [float(r[col]) if r.get(col) else None for r in runs]
            s = summarize(times, ends, a.by)
            shown = ", ".join(f"{t:.0f}" if t is not None else f">{s['censor']:.0f}" for t in s["sorted"])
            by = (f"{s['by_count']}/{s['n']} = {s['by_fraction']:.2f} [{s['by_lo']:.2f}, {s['by_hi']:.2f}]"
                  if "by_count" in s else "runs end before it")
            median = f"{s['median']:.0f}" if "median" in s else f">{s['median_bound']:.0f}"
            print(f"| {level} | {s['reached']}/{s['n']} | {shown} | {by} | {median} |")
            table.append({"point": point, "level": level, "runs": s["n"], "reached": s["reached"],
                          "by": a.by, "reached_by": s.get("by_count", ""), "fraction_by": s.get("by_fraction", ""),
                          "fraction_by_lo68": s.get("by_lo", ""), "fraction_by_hi68": s.get("by_hi", ""),
                          "median": s.get("median", ""), "median_lower_bound": s.get("median_bound", "")})
    print(f"\n(fractions with their 68 % Wilson interval; '>T': not reached within the run, censored)")
    if a.plot:
        plot_runs(a.sweep_dir, rows, a.by, a.plot)
    if a.csv:
        with open(a.csv, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(table[0]))
            w.writeheader()
            w.writerows(table)
    return 0


if __name__ == "__main__":
    sys.exit(main())
