#!/usr/bin/env python3
"""Finished runs kept in git, so that a long study survives a change of machine.

`granseg sweep` and `granseg reproduce` reuse a run whose directory holds summary.json and a
config.toml equal to the run's resolved config, and re-analyse its segregation from
timeseries.csv when the rules change. A study that takes longer than one session on this
machine therefore needs only those files of its finished runs to go on elsewhere; the
checkpoints of unfinished runs do not travel (a checkpoint refuses a different build).

    granseg_archive.py save OUT ARCHIVE      # copy OUT's finished runs into ARCHIVE
    granseg_archive.py restore ARCHIVE OUT   # put them back where a sweep looks for them

What is kept of each finished run (a directory with summary.json and config.toml):
config.toml and summary.json as they are; timeseries.csv gzipped and cut to the columns the
tables, the segregation analysis and the reports read (KEPT_COLUMNS: the energy columns go,
so `granseg plot RUN` of a restored run skips energy.png); profile.csv gzipped. Checkpoints,
snapshots and final states are not kept. `save` rewrites only what changed; `restore` leaves
alone every run that OUT already holds finished, and replaces the files of an unfinished one.
"""
import argparse
import csv
import gzip
import io
import os
import shutil
import sys

KEPT_COLUMNS = ["t", "N_1", "N_2", "eps_1", "flux_12", "flux_21", "crossings_12", "crossings_21"]
PLAIN_FILES = ["config.toml", "summary.json"]
GZIPPED_FILES = ["timeseries.csv", "profile.csv"]


def finished_runs(root):
    """Directories under root (relative paths, sorted) that hold a finished run."""
    found = []
    for here, dirs, files in os.walk(root):
        dirs.sort()
        if "summary.json" in files and "config.toml" in files:
            found.append(os.path.relpath(here, root))
    return found


def thinned_timeseries(text):
    """timeseries.csv cut to KEPT_COLUMNS (those it has, in its own order)."""
    rows = csv.reader(io.StringIO(text))
    header = next(rows, None)
    if header is None:
        return text
    keep = [i for i, name in enumerate(header) if name in KEPT_COLUMNS]
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    for row in [header] + list(rows):
        w.writerow([row[i] for i in keep if i < len(row)])
    return out.getvalue()


def write_if_changed(path, data):
    """Writes bytes to path unless it already holds them; True when it wrote."""
    if os.path.exists(path):
        with open(path, "rb") as f:
            if f.read() == data:
                return False
    os.makedirs(os.path.dirname(path), exist_ok=True)
    tmp = path + ".tmp"
    with open(tmp, "wb") as f:
        f.write(data)
    os.replace(tmp, path)
    return True


def gzip_bytes(text):
    # mtime 0: the same text gives the same bytes, so `save` leaves unchanged runs unchanged in git
    return gzip.compress(text.encode(), compresslevel=9, mtime=0)


def save(out, archive):
    runs = finished_runs(out)
    written = 0
    for rel in runs:
        src, dst = os.path.join(out, rel), os.path.join(archive, rel)
        changed = False
        for name in PLAIN_FILES:
            with open(os.path.join(src, name), "rb") as f:
                changed |= write_if_changed(os.path.join(dst, name), f.read())
        for name in GZIPPED_FILES:
            path = os.path.join(src, name)
            if not os.path.exists(path):
                continue
            with open(path) as f:
                text = f.read()
            if name == "timeseries.csv":
                text = thinned_timeseries(text)
            changed |= write_if_changed(os.path.join(dst, name + ".gz"), gzip_bytes(text))
        written += changed
    print(f"granseg_archive: {len(runs)} finished runs in {out}, {written} new or changed in {archive}")
    return 0


def restore(archive, out):
    runs = finished_runs(archive)
    restored = 0
    for rel in runs:
        src, dst = os.path.join(archive, rel), os.path.join(out, rel)
        if os.path.exists(os.path.join(dst, "summary.json")):
            continue  # finished here already: this machine's files are at least as complete
        os.makedirs(dst, exist_ok=True)
        for name in ["checkpoint.bin"]:  # an unfinished run's state, now superseded
            if os.path.exists(os.path.join(dst, name)):
                os.remove(os.path.join(dst, name))
        for name in GZIPPED_FILES:
            path = os.path.join(src, name + ".gz")
            if os.path.exists(path):
                with gzip.open(path, "rb") as f, open(os.path.join(dst, name), "wb") as g:
                    shutil.copyfileobj(f, g)
        # summary.json last: a run counts as finished only once its other files are in place
        for name in ["config.toml", "summary.json"]:
            shutil.copyfile(os.path.join(src, name), os.path.join(dst, name))
        restored += 1
    print(f"granseg_archive: {len(runs)} finished runs in {archive}, {restored} restored into {out}")
    return 0


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="command", required=True)
    s = sub.add_parser("save", help="copy OUT's finished runs into ARCHIVE")
    s.add_argument("out")
    s.add_argument("archive")
    r = sub.add_parser("restore", help="put ARCHIVE's finished runs back into OUT")
    r.add_argument("archive")
    r.add_argument("out")
    a = p.parse_args(argv)
    src = a.out if a.command == "save" else a.archive
    if not os.path.isdir(src):
        print(f"granseg_archive: {src} is not a directory", file=sys.stderr)
        return 2
    return save(a.out, a.archive) if a.command == "save" else restore(a.archive, a.out)


if __name__ == "__main__":
    sys.exit(main())
