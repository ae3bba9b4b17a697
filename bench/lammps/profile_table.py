#!/usr/bin/env python3
"""Density-profile table of granseg (lever arm radius, contact_point) and LAMMPS, for
bench/profile_vs_lammps (which passes the arguments; see its header).

Quantity, for each code: the fraction of particle centres per slab (SLABS slabs of [0, L],
beyond L in the last), sampled every EVERY steps over the steady interval [T/2, T], split into
BLOCKS equal time blocks; per block the fraction is (centres counted in the slab) / (all centres
counted); the result is the mean over blocks with the block standard error
sd(blocks) / sqrt(BLOCKS). This is granseg's DensityProfile estimator (profile.csv).

granseg: profile.csv gives the fractions and errors. The per-block counts are read from the run's
final checkpoint.bin (record "profile.block_counts"), which gives the ratio first/last slab per
block; the fractions recomputed from them are checked against profile.csv.
LAMMPS: fix ave/chunk writes one block of mean slab counts per SAMPLES samples (steps
S - (SAMPLES-1) EVERY ... S); each output block goes to the time block holding the mid time of
its samples, (S - (SAMPLES-1) EVERY / 2) dt, if that lies in [T/2, T].

Ratio first/last: mean over blocks of the per-block ratio, with its block standard error.
Comparison rule: two codes agree on a quantity when |difference| <= 2 sqrt(se_1^2 + se_2^2).
"""
import argparse
import csv
import json
import math
import struct
import sys
import tomllib


def block_mean(values):
    n = len(values)
    m = sum(values) / n
    se = math.sqrt(sum((v - m) ** 2 for v in values) / (n - 1) / n) if n > 1 else float("nan")
    return m, se


def checkpoint_blocks(path, blocks, slabs):
    """Per-block slab counts from granseg's checkpoint: records [u32 len][tag][u32 size][u64 n][data]."""
    data = open(path, "rb").read()

    def record(tag):
        t = tag.encode()
        key = struct.pack("<I", len(t)) + t
        i = data.find(key)
        if i < 0 or data.find(key, i + 1) >= 0:
            sys.exit(f"profile_table: record {tag} not found once in {path}")
        i += len(key)
        size, count = struct.unpack_from("<IQ", data, i)
        i += 12
        return size, count, data[i:i + size * count]

    size, count, raw = record("profile.block_counts")
    if size != 8 or count != blocks * slabs:
        sys.exit(f"profile_table: {path}: profile.block_counts has {count} elements of {size} bytes")
    counts = struct.unpack(f"<{count}d", raw)
    return [list(counts[b * slabs:(b + 1) * slabs]) for b in range(blocks)]


def lammps_blocks(path, dt, every, samples, t0, t1, blocks, slabs):
    per_block = [[0.0] * slabs for _ in range(blocks)]
    outputs = [0] * blocks
    width = (t1 - t0) / blocks
    with open(path) as f:
        lines = [ln.split() for ln in f if not ln.startswith("#") and ln.strip()]
    i = 0
    while i < len(lines):
        step, nchunk, total = int(lines[i][0]), int(lines[i][1]), float(lines[i][2])
        if nchunk != slabs:
            sys.exit(f"profile_table: LAMMPS wrote {nchunk} chunks, expected {slabs}")
        rows = lines[i + 1:i + 1 + nchunk]
        if len(rows) < nchunk:
            break  # a block being written
        i += 1 + nchunk
        t_mid = (step - (samples - 1) * every / 2.0) * dt
        if not (t0 <= t_mid <= t1):
            continue
        b = min(max(int(math.floor((t_mid - t0) / width)), 0), blocks - 1)
        for k, r in enumerate(rows):
            per_block[b][k] += float(r[2]) * samples  # Ncount is the mean over the samples
        outputs[b] += 1
    return per_block, outputs


def summarize(per_block):
    fr = [[c / sum(blk) for c in blk] for blk in per_block if sum(blk) > 0]
    slabs = len(fr[0])
    frac = [block_mean([f[k] for f in fr]) for k in range(slabs)]
    ratio = block_mean([f[0] / f[-1] for f in fr])
    aligned = [[c / sum(blk) for c in blk] if sum(blk) > 0 else [float("nan")] * slabs for blk in per_block]
    return frac, ratio, len(fr), aligned


def lammps_transient(path, dt, every, samples, T, slabs, width=1.0):
    """Cool-end slab fraction of LAMMPS in windows of `width` seconds over the whole run."""
    n = int(math.ceil(T / width - 1e-9))
    first, total = [0.0] * n, [0.0] * n
    with open(path) as f:
        lines = [ln.split() for ln in f if not ln.startswith("#") and ln.strip()]
    i = 0
    while i + slabs < len(lines):
        step = int(lines[i][0])
        rows = lines[i + 1:i + 1 + slabs]
        i += 1 + slabs
        t_mid = (step - (samples - 1) * every / 2.0) * dt
        w = min(int(t_mid / width), n - 1)
        first[w] += float(rows[0][2])
        total[w] += sum(float(r[2]) for r in rows)
    return [(w * width, (w + 1) * width, first[w] / total[w] if total[w] else float("nan")) for w in range(n)]


def main():
    ap = argparse.ArgumentParser()
    for a in ("out", "seed", "duration", "dt", "steps", "every", "blocks", "slabs"):
        ap.add_argument("--" + a, required=True)
    ap.add_argument("--samples", default="10")
    ap.add_argument("--no-lammps", action="store_true", help="granseg's two runs only (no LAMMPS run in OUT)")
    a = ap.parse_args()
    out, T, dt = a.out, float(a.duration), float(a.dt)
    steps, every, blocks, slabs, samples = int(a.steps), int(a.every), int(a.blocks), int(a.slabs), int(a.samples)
    t0, t1 = T / 2.0, T  # granseg's SteadyInterval: [measure.steady_start = T/2, run.duration]

    codes = {}
    for arm in ("radius", "contact_point"):
        d = f"{out}/granseg_{arm}"
        s = json.load(open(f"{d}/summary.json"))
        if s["steps"] != steps:
            sys.exit(f"profile_table: {d} ran {s['steps']} steps, expected {steps}")
        prof = list(csv.DictReader(open(f"{d}/profile.csv")))
        per_block = checkpoint_blocks(f"{d}/checkpoint.bin", blocks, slabs)
        frac, ratio, nb, fr = summarize(per_block)
        for k, row in enumerate(prof):  # the recomputed estimator is granseg's own
            for got, want in ((frac[k][0], row["fraction"]), (frac[k][1], row["fraction_stderr"])):
                if abs(got - float(want)) > 1e-6 * max(abs(float(want)), 1e-12) + 1e-12:
                    sys.exit(f"profile_table: {d}: slab {k} recomputed {got} but profile.csv has {want}")
        codes[f"granseg_{arm}"] = {"frac": frac, "ratio": ratio, "blocks": nb, "per_block": fr,
                                   "samples": s["profile"]["samples"]}

    if not a.no_lammps:
        log = open(f"{out}/lammps.log").read()
        if f"for {steps} steps with" not in log:
            sys.exit(f"profile_table: {out}/lammps.log has no finished run of {steps} steps")
        per_block, outputs = lammps_blocks(f"{out}/lammps_profile.txt", dt, every, samples, t0, t1, blocks, slabs)
        frac, ratio, nb, fr = summarize(per_block)
        codes["lammps"] = {"frac": frac, "ratio": ratio, "blocks": nb, "per_block": fr, "samples": samples * sum(outputs),
                           "outputs_per_block": outputs}

    names = list(codes)
    with open(f"{out}/profile_table.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["seed", "duration_s", "slab", "x_lo", "x_hi"] +
                   [f"{n}_{q}" for n in names for q in ("fraction", "stderr")])
        cfg_len = tomllib.load(open(f"{out}/state/config.toml", "rb"))["cell"]["length"]
        for k in range(slabs):
            w.writerow([a.seed, a.duration, k, f"{k * cfg_len / slabs:.6g}", f"{(k + 1) * cfg_len / slabs:.6g}"] +
                       [f"{codes[n]['frac'][k][j]:.6g}" for n in names for j in (0, 1)])

    # Per steady block: the cool-end fraction and the ratio, to see that there is no trend.
    with open(f"{out}/blocks.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["seed", "block", "t_lo", "t_hi"] + [f"{n}_{q}" for n in names for q in ("first", "ratio")])
        bw = (t1 - t0) / blocks
        for b in range(blocks):
            w.writerow([a.seed, b, f"{t0 + b * bw:.6g}", f"{t0 + (b + 1) * bw:.6g}"] +
                       [f"{x:.6g}" for n in names
                        for x in (codes[n]["per_block"][b][0], codes[n]["per_block"][b][0] / codes[n]["per_block"][b][-1])])
    # LAMMPS over the whole run, per second: the approach to the steady state.
    with open(f"{out}/lammps_transient.csv" if not a.no_lammps else "/dev/null", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["seed", "t_lo", "t_hi", "lammps_first_fraction"])
        for lo, hi, x in ([] if a.no_lammps else lammps_transient(f"{out}/lammps_profile.txt", dt, every, samples, T, slabs)):
            w.writerow([a.seed, f"{lo:g}", f"{hi:g}", f"{x:.6g}"])

    def agree(x, y):
        d = x[0] - y[0]
        c = math.hypot(x[1], y[1])
        return d, c, abs(d) <= 2.0 * c

    rows = []
    for n in names:
        c = codes[n]
        rows.append({"seed": a.seed, "duration_s": a.duration, "steady_s": f"[{t0:g}, {t1:g}]", "code": n,
                     "samples": c["samples"], "blocks": c["blocks"],
                     "first_fraction": c["frac"][0][0], "first_stderr": c["frac"][0][1],
                     "last_fraction": c["frac"][-1][0], "last_stderr": c["frac"][-1][1],
                     "ratio_first_last": c["ratio"][0], "ratio_stderr": c["ratio"][1]})
    with open(f"{out}/summary.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})

    md = [f"# Density profile, granseg vs LAMMPS: seed {a.seed}, {a.duration} s simulated, "
          f"steady interval [{t0:g}, {t1:g}] s, {blocks} blocks",
          "",
          "| code | samples | cool-end slab fraction (x < L/20) | last slab fraction | first/last ratio |",
          "|---|---|---|---|---|"]
    for r in rows:
        md.append(f"| {r['code']} | {r['samples']} | {r['first_fraction']:.5f} ± {r['first_stderr']:.5f} | "
                  f"{r['last_fraction']:.5f} ± {r['last_stderr']:.5f} | "
                  f"{r['ratio_first_last']:.3f} ± {r['ratio_stderr']:.3f} |")
    md += ["", "Errors: block standard errors (10 blocks). Rule: agree when |difference| <= 2 combined "
           "standard errors, sqrt(se_1^2 + se_2^2).", ""]
    md.append("| comparison | quantity | difference | 2 x combined se | agrees |")
    md.append("|---|---|---|---|---|")
    pairs = [("granseg_radius", "lammps"), ("granseg_contact_point", "lammps"),
             ("granseg_radius", "granseg_contact_point")]
    pairs = [pq for pq in pairs if all(c in codes for c in pq)]
    verdict = {}
    for p, q in pairs:
        for label, key in (("cool-end fraction", "first"), ("first/last ratio", "ratio")):
            if key == "first":
                x, y = codes[p]["frac"][0], codes[q]["frac"][0]
            else:
                x, y = codes[p]["ratio"], codes[q]["ratio"]
            d, c, ok = agree(x, y)
            verdict[(p, q, key)] = ok
            md.append(f"| {p} - {q} | {label} | {d:+.5g} | {2 * c:.5g} | {'yes' if ok else 'no'} |")
    # Slab by slab, how many of the 20 slabs agree by the same rule.
    md.append("")
    for p, q in pairs:
        n_ok = sum(agree(codes[p]["frac"][k], codes[q]["frac"][k])[2] for k in range(slabs))
        chi2 = sum(((codes[p]["frac"][k][0] - codes[q]["frac"][k][0]) /
                    math.hypot(codes[p]["frac"][k][1], codes[q]["frac"][k][1])) ** 2 for k in range(slabs))
        md.append(f"- {p} vs {q}: {n_ok} of {slabs} slabs within 2 combined se; "
                  f"sum over slabs of (difference / combined se)^2 = {chi2:.1f} (slabs are correlated: "
                  f"the fractions sum to 1)")
    # Steadiness: the cool-end fraction in the first and second half of the steady interval
    # (5 blocks each), and the lag-1 autocorrelation of the block values. A clear difference or
    # a large autocorrelation means the blocks are not independent samples of a steady state,
    # and the block standard errors above are then too small.
    md += ["", "Steadiness of the cool-end fraction within the steady interval (block values in blocks.csv):", "",
           "| code | first half | second half | second - first | lag-1 autocorrelation of blocks |",
           "|---|---|---|---|---|"]
    for n in names:
        v = [f[0] for f in codes[n]["per_block"] if not math.isnan(f[0])]
        h = len(v) // 2
        m1, s1 = block_mean(v[:h])
        m2, s2 = block_mean(v[h:])
        m = sum(v) / len(v)
        r1 = (sum((v[i] - m) * (v[i + 1] - m) for i in range(len(v) - 1)) / sum((x - m) ** 2 for x in v))
        md.append(f"| {n} | {m1:.4f} ± {s1:.4f} | {m2:.4f} ± {s2:.4f} | {m2 - m1:+.4f} ± {math.hypot(s1, s2):.4f} | {r1:+.2f} |")
    md.append("")
    open(f"{out}/summary.md", "w").write("\n".join(md) + "\n")
    print("\n".join(md))


if __name__ == "__main__":
    main()
