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
snapshots and final states are not kept. `save` rewrites only what changed (a run whose files
vanish while it is read, being run again, is skipped with a message). `restore` leaves alone
every run that OUT already holds finished, and a run OUT has begun under another config (a
study file changed since the archive was saved: its checkpoint is the newer work); it puts the
archived run in place of an unfinished run of the same config (whose run outputs it removes
first) and of a missing one.
"""
import argparse
import csv
import gzip
import io
import os
import shutil
import sys
import tempfile

KEPT_COLUMNS = ["t", "N_1", "N_2", "eps_1", "flux_12", "flux_21", "crossings_12", "crossings_21"]
PLAIN_FILES = ["config.toml", "summary.json"]
GZIPPED_FILES = ["timeseries.csv", "profile.csv"]
# What a run writes into its directory (src/run/run.cpp, kRunOutputs): cleared before a restore.
RUN_OUTPUTS = ["summary.json", "config.toml", "timeseries.csv", "profile.csv", "final_state.csv",
               "failed_state.csv", "checkpoint.bin", "snapshots"]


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
    directory = os.path.dirname(path)
    os.makedirs(directory, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=directory, prefix=".granseg_archive.")  # unique: two savers never share one
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    return True


def gzip_bytes(text):
    # mtime 0: the same text gives the same bytes, so `save` leaves unchanged runs unchanged in git
    return gzip.compress(text.encode(), compresslevel=9, mtime=0)


def save(out, archive):
    runs = finished_runs(out)
    written = 0
    for rel in runs:
        src, dst = os.path.join(out, rel), os.path.join(archive, rel)
        try:
            # Read everything first, write after: a run cleared in between is skipped whole.
            plain = {}
            for name in PLAIN_FILES:
                with open(os.path.join(src, name), "rb") as f:
                    plain[name] = f.read()
            gz = {}
            for name in GZIPPED_FILES:
                path = os.path.join(src, name)
                if os.path.exists(path):
                    with open(path) as f:
                        text = f.read()
                    gz[name] = thinned_timeseries(text) if name == "timeseries.csv" else text
        except OSError as e:
            print(f"granseg_archive: {rel} skipped ({e}): being run again?", file=sys.stderr)
            continue
        changed = False
        for name, data in plain.items():
            changed |= write_if_changed(os.path.join(dst, name), data)
        for name, text in gz.items():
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
            continue  # finished here already
        here_config = os.path.join(dst, "config.toml")
        if os.path.exists(here_config):
            with open(here_config, "rb") as f, open(os.path.join(src, "config.toml"), "rb") as g:
                if f.read() != g.read():
                    continue  # begun here under another config: its checkpoint is the newer work
        os.makedirs(dst, exist_ok=True)
        for name in RUN_OUTPUTS:  # an unfinished run of the same config, superseded
            path = os.path.join(dst, name)
            if os.path.isdir(path):
                shutil.rmtree(path)
            elif os.path.exists(path):
                os.remove(path)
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
