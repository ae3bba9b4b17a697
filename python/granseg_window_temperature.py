#!/usr/bin/env python3
"""The granular temperature and the count next to the window, from a run's VTK snapshots.

    /usr/bin/python3 python/granseg_window_temperature.py RUN_DIR [RUN_DIR ...] [--after T0]
        [--depth D] [--window NAME]

For each run directory (a `granseg run` with `run.snapshot_interval` > 0), over its snapshots
at t >= T0 (default 0): per compartment of a double cell (the one with more particles first
in each snapshot: "dense", then "dilute"), or for the single cell's whole box,
  - n: the particles in it;
  - T: the translational granular temperature, mean |v|^2 / 3 [m^2/s^2] (per unit mass; no
    mean flow is subtracted: the cell has none on average);
  - near: the same over the particles in a slab of depth D (default 5 mm) against the window,
    inside its x and z range: the divider's opening in the double cell (centres within D of the
    divider's plane, on the compartment's side), the virtual window NAME (default x20mm) on the
    side wall y = 0 in the single cell, which the flux model takes for the opening (centres
    from R, where they meet the wall, to R + D: the same volume).
Means over the snapshots with the standard error of the snapshot means (successive snapshots
are correlated where they lie closer than the gas's relaxation, a few tenths of a second: take
snapshots farther apart or read the errors as lower bounds). Sample the piston's phase
evenly: a snapshot interval that is not a multiple of the period (0.27 s at 10 Hz steps the
phase by 0.7 of a period: 10 phases in turn).
Prints a Markdown table. What it is for: whether a compartment of the double cell is the
single cell at the same count that Eq. 10 assumes (docs/model.md, "Where the premise fails").
"""
import argparse
import json
import math
import os
import statistics
import sys
import tomllib

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from granseg_plot import compartment_boundary, read_snapshot_index, read_vtk_blocks  # noqa: E402
from granseg_report import fmt, seed_mean  # noqa: E402


def temperature(velocities):
    """Mean |v|^2 / 3 of the velocities, None for none."""
    if not velocities:
        return None
    return statistics.fmean(vx * vx + vy * vy + vz * vz for vx, vy, vz in velocities) / 3.0


def regions(run_dir, depth, window):
    """(kind, selectors): selectors map a group name to (in_group(p), near_window(p)) on centres
    p = (x, y, z), from the run's summary.json geometry and, for the single cell, its config's
    virtual window. The near region is a slab of the given depth from the nearest plane centres
    can reach: the divider's own plane inside the opening (centres pass through it), the side
    wall's plane plus a radius in the single cell (a centre stays R from a wall), so that the
    two count particles in the same volume."""
    with open(os.path.join(run_dir, "summary.json")) as f:
        geo = json.load(f).get("geometry", {})
    if geo.get("kind") == "double":
        wall = compartment_boundary(geo)
        lo = geo["window_center"] - 0.5 * geo["window_width"]
        hi = geo["window_center"] + 0.5 * geo["window_width"]
        bottom = geo.get("window_bottom", 0.0)
        top = bottom + geo.get("window_height", geo.get("height", math.inf))

        def opening(p):
            return lo < p[0] < hi and bottom <= p[2] <= top

        return "double", {
            "1": (lambda p: p[1] < wall, lambda p: wall - depth < p[1] < wall and opening(p)),
            "2": (lambda p: p[1] >= wall, lambda p: wall <= p[1] < wall + depth and opening(p))}
    with open(os.path.join(run_dir, "config.toml"), "rb") as f:
        config = tomllib.load(f)
    found = [w for w in config.get("virtual_windows", []) if w.get("name") == window]
    if not found:
        raise SystemExit(f"granseg_window_temperature: {run_dir}: no virtual window named {window}")
    radius = config.get("particles", {}).get("radius", 0.0)
    lo = found[0]["center"] - 0.5 * found[0]["width"]
    hi = found[0]["center"] + 0.5 * found[0]["width"]
    bottom = found[0].get("bottom", 0.0)
    top = bottom + found[0].get("height", math.inf)
    return "single", {"cell": (lambda p: True,
                               lambda p: p[1] < radius + depth and lo < p[0] < hi and bottom <= p[2] <= top)}


def snapshot_rows(run_dir, after, depth, window):
    """Per snapshot at t >= after: a list of (group, n, T, n_near, T_near), groups ordered
    dense first for the double cell."""
    kind, groups = regions(run_dir, depth, window)
    index_path = os.path.join(run_dir, "snapshots", "snapshot_index.csv")
    if not os.path.exists(index_path):
        raise SystemExit(f"granseg_window_temperature: {run_dir}: no snapshots/snapshot_index.csv")
    out = []
    for t, rel in read_snapshot_index(index_path):
        if t < after:
            continue
        blocks = read_vtk_blocks(os.path.join(run_dir, rel))
        pts, vel = blocks["points"], blocks.get("velocity")
        if vel is None:
            raise SystemExit(f"granseg_window_temperature: {rel}: no velocity block")
        rows = []
        for name, (inside, near) in groups.items():
            v_all = [v for p, v in zip(pts, vel) if inside(p)]
            v_near = [v for p, v in zip(pts, vel) if near(p)]
            rows.append((name, len(v_all), temperature(v_all), len(v_near), temperature(v_near)))
        if kind == "double":
            rows.sort(key=lambda r: -r[1])
            rows = [("dense",) + rows[0][1:], ("dilute",) + rows[1][1:]]
        out.append(rows)
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--after", type=float, default=0.0, help="first snapshot time used [s]")
    ap.add_argument("--depth", type=float, default=0.005, help="distance from the window's plane [m]")
    ap.add_argument("--window", default="x20mm", help="the single cell's virtual window")
    args = ap.parse_args(argv)
    print("| run | group | snapshots | n | T [m²/s²] | n near the window | T near the window [m²/s²] |")
    print("|---|---|---|---|---|---|---|")
    for run_dir in args.runs:
        snaps = snapshot_rows(run_dir, args.after, args.depth, args.window)
        if not snaps:
            print(f"| {run_dir} | – | 0 | – | – | – | – |")
            continue
        for k, name in enumerate(r[0] for r in snaps[0]):
            col = [s[k] for s in snaps]
            cells = [seed_mean([c[j] for c in col])[:2] for j in (1, 2, 3, 4)]
            print(f"| {run_dir} | {name} | {len(snaps)} | {fmt(*cells[0], digits=4)} | {fmt(*cells[1])} | "
                  f"{fmt(*cells[2])} | {fmt(*cells[3])} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
