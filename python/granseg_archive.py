#!/usr/bin/env python3
"""Finished runs kept in git, so that a long study survives a change of machine.

`granseg sweep` and `granseg reproduce` reuse a run whose directory holds summary.json and a
config.toml equal to the run's resolved config, and re-analyse its segregation from
timeseries.csv when the rules change. A study that takes longer than one session on this
machine therefore needs only those files of its finished runs to go on elsewhere. A run still
in progress can travel too, with `save --unfinished`: its checkpoint resumes only with the build
that wrote it (scripts/background_studies.sh rebuilds that commit on a new machine), and a
sweep whose build differs starts such a run again from t = 0, as it would without the archive.

    granseg_archive.py save OUT ARCHIVE      # copy OUT's finished runs into ARCHIVE
    granseg_archive.py save --unfinished OUT ARCHIVE   # and the checkpoints of unfinished ones
    granseg_archive.py restore ARCHIVE OUT   # put them back where a sweep looks for them

What is kept of each finished run (a directory with summary.json and config.toml):
config.toml and summary.json as they are; timeseries.csv gzipped and cut to the columns the
tables, the segregation analysis and the reports read (KEPT_COLUMNS: the energy columns go,
so `granseg plot RUN` of a restored run skips energy.png); profile.csv gzipped. Checkpoints,
snapshots and final states are not kept. Of OUT itself, what `granseg reproduce` was run with
there (its reproduce.json's mode and --set overrides) goes into ARCHIVE/reproduction.json
(REPRODUCTION_FILE): a report of the restored runs of a calibrated reproduction needs the
overrides (scripts/full_tables.sh reads them from the archive). Only those two fields, so that
the file changes when they do, not with each call's run counts; `restore` leaves it. What is kept of an unfinished run (a directory with
checkpoint.bin and config.toml, no summary.json), with --unfinished only: config.toml,
checkpoint.bin and the whole timeseries.csv (a resume appends to it), in the archived run's
resume/ (RESUME_DIR), gzipped but for config.toml; one that writes snapshots is skipped (its
snapshots would have to travel too). `save` rewrites only what changed (a run whose files
vanish while it is read, being run again, is skipped with a message). `restore` leaves alone
every run that OUT already holds finished, and a run OUT has begun under another config (a
study file changed since the archive was saved: its checkpoint is the newer work); it puts the
archived run in place of an unfinished run of the same config (whose run outputs it removes
first) and of a missing one. An archived unfinished run goes back unless OUT holds that run
(same config) finished, or going on and at least as far (its series as long), or a checkpoint
of another config; a finished run of another config in OUT is superseded by it. Where the
archive holds both a finished run and a resume/ at one path, the one of the two with the same
config is the finished run's stale checkpoint and is ignored; with another config the resume/
is the newer work (the path begun again under a changed study) and goes back instead. A
finished run's save removes its own resume/, and one of another config saved (its saved_utc)
before the run finished: a stop's checkpoint of a run that the study then changed and that began
again and finished; not one saved after it, or of unknown age (saved before saved_utc existed).
"Same config" is
config.toml without its leading comment lines (run_config), which name the build: the same run
finished by one build and saved in progress by another is one run (granseg's own reuse strips the
same lines; it also resolves an older file with this build's defaults, which this script does not,
so a key added since makes a config "another" here). Two checkpoints are compared with their
headers: each resumes only with its own build.
"""
import argparse
import calendar
import csv
import gzip
import io
import json
import os
import shutil
import sys
import tempfile
import time

KEPT_COLUMNS = ["t", "N_1", "N_2", "eps_1", "flux_12", "flux_21", "crossings_12", "crossings_21"]
PLAIN_FILES = ["config.toml", "summary.json"]
GZIPPED_FILES = ["timeseries.csv", "profile.csv"]
# What a run writes into its directory (src/run/run.cpp, kRunOutputs): cleared before a restore.
RUN_OUTPUTS = ["summary.json", "config.toml", "timeseries.csv", "profile.csv", "final_state.csv",
               "failed_state.csv", "checkpoint.bin", "snapshots"]
RESUME_DIR = "resume"
REPRODUCTION_FILE = "reproduction.json"  # in ARCHIVE: reproduce.json's mode and set
# An unfinished run's files, in the order they are read: the checkpoint before the series it
# counts bytes of (the series only grows while the run goes on), config.toml, plain, last.
RESUME_GZIPPED = ["checkpoint.bin", "timeseries.csv"]
SAVED_AT = "saved_utc"  # in resume/: when save_unfinished wrote it (UTC, ISO 8601)
SAVED_AT_FORMAT = "%Y-%m-%dT%H:%M:%SZ"


def finished_runs(root):
    """Directories under root (relative paths, sorted) that hold a finished run."""
    found = []
    for here, dirs, files in os.walk(root):
        dirs.sort()
        if "summary.json" in files and "config.toml" in files:
            found.append(os.path.relpath(here, root))
    return found


def unfinished_runs(root):
    """Directories under root (relative paths, sorted) that hold a run begun but not finished."""
    found = []
    for here, dirs, files in os.walk(root):
        dirs.sort()
        if RESUME_DIR in dirs:
            dirs.remove(RESUME_DIR)  # an archive's own copies are not runs
        if "checkpoint.bin" in files and "config.toml" in files and "summary.json" not in files:
            found.append(os.path.relpath(here, root))
    return found


def read_bytes(path):
    """The file's bytes, or None where it does not exist."""
    if not os.path.exists(path):
        return None
    with open(path, "rb") as f:
        return f.read()


def run_config(data):
    """A config.toml's bytes without its leading comment lines, which name the build that wrote
    it: two builds write the same run's config with different headers (granseg's own reuse,
    same_config in src/run/run.cpp, compares the same way). None stays None."""
    if data is None:
        return None
    while data.startswith(b"#"):
        eol = data.find(b"\n")
        data = b"" if eol < 0 else data[eol + 1:]
    return data


def same_run_config(a, b):
    """Whether config.toml bytes a and b (None: no file) are the same run's config."""
    return a is not None and b is not None and run_config(a) == run_config(b)


def archived_unfinished_runs(archive):
    """Runs archived with a resume/ that is their newest work (relative paths, sorted): those
    without a finished run beside it, and those whose finished run has another config (an
    earlier run of the path, under a study's earlier maximum, say). A resume/ beside a finished
    run of its own config is stale (the finished save that should have removed it was cut
    short) and is left out."""
    found = []
    for here, dirs, files in os.walk(archive):
        dirs.sort()
        if RESUME_DIR not in dirs:
            continue
        dirs.remove(RESUME_DIR)
        if "summary.json" in files and same_run_config(read_bytes(os.path.join(here, "config.toml")),
                                                       read_bytes(os.path.join(here, RESUME_DIR, "config.toml"))):
            continue
        found.append(os.path.relpath(here, archive))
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


def clear_run_outputs(run_dir):
    """run_dir made to exist without any of a run's outputs (RUN_OUTPUTS), before a restore."""
    os.makedirs(run_dir, exist_ok=True)
    for name in RUN_OUTPUTS:
        path = os.path.join(run_dir, name)
        if os.path.isdir(path):
            shutil.rmtree(path)
        elif os.path.exists(path):
            os.remove(path)


def gzip_bytes(text):
    # mtime 0: the same text gives the same bytes, so `save` leaves unchanged runs unchanged in git
    return gzip.compress(text.encode(), compresslevel=9, mtime=0)


def save_unfinished(out, archive):
    runs = unfinished_runs(out)
    written = 0
    for rel in runs:
        src, dst = os.path.join(out, rel), os.path.join(archive, rel, RESUME_DIR)
        if os.path.exists(os.path.join(src, "snapshots")):
            print(f"granseg_archive: {rel} not saved unfinished: it writes snapshots", file=sys.stderr)
            continue
        try:
            data = {}
            for name in RESUME_GZIPPED + ["config.toml"]:
                with open(os.path.join(src, name), "rb") as f:
                    data[name] = f.read()
        except OSError as e:
            print(f"granseg_archive: {rel} not saved unfinished ({e}): finished or cleared meanwhile?", file=sys.stderr)
            continue
        files = {"config.toml": data.pop("config.toml")}
        files.update({name + ".gz": gzip.compress(raw, compresslevel=6, mtime=0) for name, raw in data.items()})
        if all(read_bytes(os.path.join(dst, n)) == b for n, b in files.items()):
            continue
        # The three files of one moment replace the last save's as a whole: a checkpoint beside
        # another moment's series could resume into a wrong series. Killed in between, the
        # archive has no resume/ for the run, which then starts again from t = 0.
        fresh, old = dst + ".new", dst + ".old"
        for d in (fresh, old):
            shutil.rmtree(d, ignore_errors=True)
        os.makedirs(fresh)
        # When it was saved, for a finished save of the same path under another config to tell
        # a checkpoint saved before that run finished (stale) from one saved after (newer work).
        files[SAVED_AT] = time.strftime(SAVED_AT_FORMAT, time.gmtime()).encode() + b"\n"
        for name, b in files.items():
            with open(os.path.join(fresh, name), "wb") as f:
                f.write(b)
            os.chmod(os.path.join(fresh, name), 0o644)
        if os.path.exists(dst):
            os.rename(dst, old)
        os.rename(fresh, dst)
        shutil.rmtree(old, ignore_errors=True)
        written += 1
    print(f"granseg_archive: {len(runs)} unfinished runs in {out}, {written} new or changed in {archive}")


def saved_before(resume, when):
    """Whether the resume/ directory was saved (its saved_utc) before the time `when` (seconds
    since the epoch); False where it does not say when."""
    stamp = read_bytes(os.path.join(resume, SAVED_AT))
    if stamp is None:
        return False
    try:
        saved = calendar.timegm(time.strptime(stamp.decode().strip(), SAVED_AT_FORMAT))
    except (UnicodeDecodeError, ValueError):
        return False
    return saved < when


def save(out, archive, unfinished=False):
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
        # summary.json last: an archived run counts as finished only once its other files are in
        for name, text in gz.items():
            changed |= write_if_changed(os.path.join(dst, name + ".gz"), gzip_bytes(text))
        for name in PLAIN_FILES:
            changed |= write_if_changed(os.path.join(dst, name), plain[name])
        # The checkpoint this run was saved with, superseded; so is one of another config saved
        # before this run finished (a stop's save, then the study changed and the run began
        # again and finished). One of another config saved after it (the path begun again, on
        # another machine, under a changed study), or of unknown age, is newer work and stays.
        resume = os.path.join(dst, RESUME_DIR)
        if os.path.isdir(resume) and (
                same_run_config(read_bytes(os.path.join(resume, "config.toml")), plain["config.toml"])
                or saved_before(resume, os.path.getmtime(os.path.join(src, "summary.json")))):
            shutil.rmtree(resume)
            changed = True
        for leftover in (resume + ".new", resume + ".old"):  # of a save_unfinished cut short
            shutil.rmtree(leftover, ignore_errors=True)
        written += changed
    record = read_bytes(os.path.join(out, "reproduce.json"))
    if record is not None:
        used = json.loads(record)
        kept = {"mode": used.get("mode"), "set": used.get("set", [])}
        written += write_if_changed(os.path.join(archive, REPRODUCTION_FILE),
                                    (json.dumps(kept, indent=2) + "\n").encode())
    print(f"granseg_archive: {len(runs)} finished runs in {out}, {written} new or changed in {archive}")
    if unfinished:
        save_unfinished(out, archive)
    return 0


def restore(archive, out):
    runs = finished_runs(archive)
    in_progress = set(archived_unfinished_runs(archive))
    restored = 0
    for rel in runs:
        if rel in in_progress:
            continue  # an earlier run of this path; its resume/ is the newer work
        src, dst = os.path.join(archive, rel), os.path.join(out, rel)
        if os.path.exists(os.path.join(dst, "summary.json")):
            continue  # finished here already
        here = read_bytes(os.path.join(dst, "config.toml"))
        if here is not None and not same_run_config(here, read_bytes(os.path.join(src, "config.toml"))):
            continue  # begun here under another config: its checkpoint is the newer work
        clear_run_outputs(dst)  # an unfinished run of the same config, superseded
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
    restore_unfinished(archive, out)
    return 0


def restore_unfinished(archive, out):
    runs = archived_unfinished_runs(archive)
    restored = 0
    for rel in runs:
        src, dst = os.path.join(archive, rel, RESUME_DIR), os.path.join(out, rel)
        config = read_bytes(os.path.join(src, "config.toml"))
        here_config = os.path.join(dst, "config.toml")
        here = read_bytes(here_config)
        same = same_run_config(here, config)
        if os.path.exists(os.path.join(dst, "summary.json")) and same:
            continue  # finished here
        if os.path.exists(os.path.join(dst, "checkpoint.bin")):
            # Byte for byte here, header and all: a checkpoint resumes only with the build that
            # wrote it, so one of another build (the chain's, say) is kept as the newer work too.
            if here != config:
                continue  # begun here under another config or build: the newer work, as for finished runs
            # Going on here too (this machine ran it before another did): the further of the
            # two, by the series' length (one trajectory, so the longer series is the later).
            series = os.path.join(dst, "timeseries.csv")
            with gzip.open(os.path.join(src, "timeseries.csv.gz"), "rb") as f:
                archived = len(f.read())
            if os.path.exists(series) and os.path.getsize(series) >= archived:
                continue
        # A finished run of another config here is an earlier run of the path: superseded.
        clear_run_outputs(dst)
        with open(here_config, "wb") as f:
            f.write(config)
        # checkpoint.bin last: a run counts as resumable only once its series is in place
        for name in reversed(RESUME_GZIPPED):
            with gzip.open(os.path.join(src, name + ".gz"), "rb") as f, open(os.path.join(dst, name), "wb") as g:
                shutil.copyfileobj(f, g)
        restored += 1
    if runs:
        print(f"granseg_archive: {len(runs)} unfinished runs in {archive}, {restored} restored into {out}")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="command", required=True)
    s = sub.add_parser("save", help="copy OUT's finished runs into ARCHIVE")
    s.add_argument("--unfinished", action="store_true",
                   help="also the checkpoints of OUT's unfinished runs (into each run's resume/)")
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
    return save(a.out, a.archive, a.unfinished) if a.command == "save" else restore(a.archive, a.out)


if __name__ == "__main__":
    sys.exit(main())
