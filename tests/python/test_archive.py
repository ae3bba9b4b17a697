"""python/granseg_archive.py: a sweep's finished runs saved, the sweep's directory deleted (a new
machine), the runs restored and the same sweep run again: it must reuse every run (none run
again) and write the same results.csv, byte for byte. Needs build/granseg:

    python3 -m pytest -q tests/python/test_archive.py
"""
import calendar
import gzip
import importlib.util
import json
import os
import shutil
import subprocess
import time

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CLI = os.path.join(ROOT, "build", "granseg")

_spec = importlib.util.spec_from_file_location("granseg_archive", os.path.join(ROOT, "python", "granseg_archive.py"))
ga = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(ga)

# Two seeds of a small double cell, long enough for a few window crossings.
SWEEP = """base = "{base}"
seeds = 2
[set]
"run.duration" = 0.05
"run.progress_interval" = 0.0
"run.output_interval" = 0.01
[grid]
"particles.count" = [80]
"""


def sweep(toml, out):
    return subprocess.run([CLI, "sweep", toml, "--out", out, "--jobs", "1"], capture_output=True, text=True, check=True)


@pytest.mark.skipif(not os.path.exists(CLI), reason="build/granseg not built")
def test_restored_runs_are_reused_and_give_the_same_table(tmp_path):
    toml = tmp_path / "tiny.toml"
    toml.write_text(SWEEP.format(base=os.path.join(ROOT, "scenarios", "sj10.toml")))
    out, archive = str(tmp_path / "out"), str(tmp_path / "archive")
    sweep(str(toml), out)
    with open(os.path.join(out, "results.csv")) as f:
        table = f.read()

    assert ga.main(["save", out, archive]) == 0
    saved = ga.finished_runs(archive)
    assert saved == ["runs/p000/s1", "runs/p000/s2"]
    run = os.path.join(archive, saved[0])
    assert sorted(os.listdir(run)) == ["config.toml", "profile.csv.gz", "summary.json", "timeseries.csv.gz"]
    with gzip.open(os.path.join(run, "timeseries.csv.gz"), "rt") as f:
        header = f.readline().strip().split(",")
    assert header == [c for c in ga.KEPT_COLUMNS if c in header] and "N_1" in header and "crossings_21" in header
    assert "kinetic_translational" not in header

    # A second save of the same runs writes nothing (the gzip carries no time stamp).
    before = {p: os.path.getmtime(os.path.join(archive, p, "timeseries.csv.gz")) for p in saved}
    ga.main(["save", out, archive])
    assert before == {p: os.path.getmtime(os.path.join(archive, p, "timeseries.csv.gz")) for p in saved}

    shutil.rmtree(out)
    assert ga.main(["restore", archive, out]) == 0
    again = sweep(str(toml), out)
    assert "2 reused" in again.stderr + again.stdout
    with open(os.path.join(out, "results.csv")) as f:
        assert f.read() == table


@pytest.mark.skipif(not os.path.exists(CLI), reason="build/granseg not built")
def test_a_restored_run_loads_as_a_run(tmp_path):
    """The Python module (build/python on PYTHONPATH, as scripts/test.sh sets it) reads a run
    restored from the archive as a Run: its summary and thinned series, and says what the
    archive does not keep."""
    granseg = pytest.importorskip("granseg")
    toml = tmp_path / "tiny.toml"
    toml.write_text(SWEEP.format(base=os.path.join(ROOT, "scenarios", "sj10.toml")))
    out, archive = str(tmp_path / "out"), str(tmp_path / "archive")
    sweep(str(toml), out)
    ga.main(["save", out, archive])
    shutil.rmtree(out)
    ga.main(["restore", archive, out])
    restored = granseg.load(os.path.join(out, "runs", "p000", "s1"))
    assert isinstance(restored, granseg.Run)
    assert restored.summary["N"] == 80 and restored.segregation is not None
    assert len(restored.timeseries["N_1"]) > 1
    with pytest.raises(FileNotFoundError, match="restored from the archive"):
        restored.final_state


def test_restore_leaves_a_finished_run_alone_and_replaces_an_unfinished_one(tmp_path):
    archive, out = tmp_path / "archive", tmp_path / "out"
    for seed in ("s1", "s2"):
        d = archive / "runs" / "p000" / seed
        d.mkdir(parents=True)
        (d / "config.toml").write_text("archived\n")
        (d / "summary.json").write_text("{\"archived\": true}\n")
    done = out / "runs" / "p000" / "s1"
    done.mkdir(parents=True)
    (done / "config.toml").write_text("here\n")
    (done / "summary.json").write_text("{\"here\": true}\n")
    unfinished = out / "runs" / "p000" / "s2"
    unfinished.mkdir(parents=True)
    (unfinished / "checkpoint.bin").write_bytes(b"other build")
    ga.main(["restore", str(archive), str(out)])
    assert (done / "summary.json").read_text() == "{\"here\": true}\n"
    assert (unfinished / "summary.json").read_text() == "{\"archived\": true}\n"
    assert not (unfinished / "checkpoint.bin").exists()


def test_a_missing_source_is_refused(tmp_path):
    assert ga.main(["save", str(tmp_path / "nothing"), str(tmp_path / "archive")]) == 2


def archived_and_here(tmp_path, config):
    """An archive holding one finished run of `config`, and the run's directory in OUT."""
    archive, out = tmp_path / "archive", tmp_path / "out"
    d = archive / "runs" / "p000" / "s1"
    d.mkdir(parents=True)
    (d / "config.toml").write_text(config)
    (d / "summary.json").write_text("{}\n")
    here = out / "runs" / "p000" / "s1"
    here.mkdir(parents=True)
    return archive, out, here


def test_restore_keeps_a_run_begun_under_another_config(tmp_path):
    archive, out, here = archived_and_here(tmp_path, "old study\n")
    (here / "config.toml").write_text("changed study\n")
    (here / "checkpoint.bin").write_bytes(b"newer work")
    ga.main(["restore", str(archive), str(out)])
    assert (here / "checkpoint.bin").read_bytes() == b"newer work"
    assert not (here / "summary.json").exists()


def test_restore_clears_the_outputs_of_an_unfinished_run_of_the_same_config(tmp_path):
    archive, out, here = archived_and_here(tmp_path, "same\n")
    (here / "snapshots").mkdir()
    (here / "config.toml").write_text("same\n")
    (here / "final_state.csv").write_text("another run's\n")
    (here / "timeseries.csv").write_text("t\n0\n")
    ga.main(["restore", str(archive), str(out)])
    assert sorted(os.listdir(here)) == ["config.toml", "summary.json"]


def test_save_leaves_no_temporary_files(tmp_path):
    run = tmp_path / "out" / "runs" / "p000" / "s1"
    run.mkdir(parents=True)
    (run / "config.toml").write_text("c\n")
    (run / "summary.json").write_text("{}\n")
    (run / "timeseries.csv").write_text("t,N_1,energy\n0,5,1\n")
    ga.main(["save", str(tmp_path / "out"), str(tmp_path / "archive")])
    names = sorted(os.listdir(tmp_path / "archive" / "runs" / "p000" / "s1"))
    assert names == ["config.toml", "summary.json", "timeseries.csv.gz"]
    with gzip.open(tmp_path / "archive" / "runs" / "p000" / "s1" / "timeseries.csv.gz", "rt") as f:
        assert f.read() == "t,N_1\n0,5\n"


def test_save_keeps_what_the_reproduction_was_run_with_and_restore_leaves_it(tmp_path):
    """reproduce.json's mode and --set overrides go into the archive's reproduction.json, and
    follow a change of them but not of the run counts; restore does not put anything back at
    OUT's top (reproduce writes its own reproduce.json)."""
    out, archive = tmp_path / "out", tmp_path / "archive"
    run = out / "fig8" / "runs" / "p000" / "s1"
    run.mkdir(parents=True)
    (run / "config.toml").write_text("c\n")
    (run / "summary.json").write_text("{}\n")
    record = {"mode": "full", "set": ["contact.wall.restitution=0.95"], "runs_reused": 0, "studies": []}
    (out / "reproduce.json").write_text(json.dumps(record))
    ga.main(["save", str(out), str(archive)])
    kept = archive / ga.REPRODUCTION_FILE
    assert json.loads(kept.read_text()) == {"mode": "full", "set": ["contact.wall.restitution=0.95"]}
    written = kept.stat().st_mtime_ns
    time.sleep(0.01)
    record["runs_reused"] = 1
    (out / "reproduce.json").write_text(json.dumps(record))
    ga.main(["save", str(out), str(archive)])
    assert kept.stat().st_mtime_ns == written  # the counts alone change nothing
    record["set"].append("run.snapshot_interval=0")
    (out / "reproduce.json").write_text(json.dumps(record))
    ga.main(["save", str(out), str(archive)])
    assert json.loads(kept.read_text())["set"] == record["set"]
    elsewhere = tmp_path / "elsewhere"
    ga.main(["restore", str(archive), str(elsewhere)])
    assert (elsewhere / "fig8" / "runs" / "p000" / "s1" / "summary.json").exists()
    assert sorted(os.listdir(elsewhere)) == ["fig8"]


def table_without_wall_time(path):
    """A results.csv without its wall_time_s column (which a resumed run's segments sum)."""
    import csv
    with open(path) as f:
        rows = list(csv.reader(f))
    drop = rows[0].index("wall_time_s")
    return [[v for i, v in enumerate(r) if i != drop] for r in rows]


@pytest.mark.skipif(not os.path.exists(CLI), reason="build/granseg not built")
def test_an_interrupted_run_saved_unfinished_goes_on_elsewhere_to_the_same_table(tmp_path):
    """A sweep stopped by SIGTERM mid-run (a session's end), its directory saved with
    --unfinished, deleted (a new machine) and restored: the same build resumes the run from its
    checkpoint, not from t = 0, and the table equals an uninterrupted sweep's, byte for byte."""
    import signal
    import time
    toml = tmp_path / "long.toml"
    toml.write_text(SWEEP.replace('"run.duration" = 0.05', '"run.duration" = 3.0\n"run.checkpoint_interval" = 0.02\n"run.snapshot_interval" = 0.0')
                    .replace("seeds = 2", "seeds = 1").format(base=os.path.join(ROOT, "scenarios", "sj10.toml")))
    reference = str(tmp_path / "reference")
    sweep(str(toml), reference)
    table = table_without_wall_time(os.path.join(reference, "results.csv"))

    out, archive = str(tmp_path / "out"), str(tmp_path / "archive")
    run = os.path.join(out, "runs", "p000", "s1")
    p = subprocess.Popen([CLI, "sweep", str(toml), "--out", out, "--jobs", "1"],
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 60
    while not os.path.exists(os.path.join(run, "checkpoint.bin")) and time.monotonic() < deadline:
        time.sleep(0.005)
    p.send_signal(signal.SIGTERM)
    p.wait(timeout=60)
    assert not os.path.exists(os.path.join(run, "summary.json")), "the run finished before the signal: lengthen it"
    assert ga.unfinished_runs(out) == ["runs/p000/s1"]

    assert ga.main(["save", "--unfinished", out, archive]) == 0
    assert ga.finished_runs(archive) == [] and ga.archived_unfinished_runs(archive) == ["runs/p000/s1"]
    assert sorted(os.listdir(os.path.join(archive, "runs", "p000", "s1", "resume"))) == [
        "checkpoint.bin.gz", "config.toml", "saved_utc", "timeseries.csv.gz"]
    shutil.rmtree(out)
    assert ga.main(["restore", archive, out]) == 0
    sweep(str(toml), out)
    assert table_without_wall_time(os.path.join(out, "results.csv")) == table
    with open(os.path.join(run, "timeseries.csv"), "rb") as f, \
            open(os.path.join(reference, "runs", "p000", "s1", "timeseries.csv"), "rb") as g:
        assert f.read() == g.read()
    with open(os.path.join(run, "summary.json")) as f:
        assert json.load(f)["run_segments"] == 2  # resumed once, not run again from t = 0

    # The finished run's save drops the checkpoint it was archived with.
    ga.main(["save", out, archive])
    assert ga.finished_runs(archive) == ["runs/p000/s1"] and ga.archived_unfinished_runs(archive) == []
    assert not os.path.exists(os.path.join(archive, "runs", "p000", "s1", "resume"))


def test_an_archived_unfinished_run_replaces_only_older_work_here(tmp_path):
    """OUT's own state wins where it is the same run finished, the same run further along (a
    longer series), or a run begun under another config; the archived run in progress goes
    back over the same run less far along, a finished run of another config, or nothing."""
    archive, out = tmp_path / "archive", tmp_path / "out"
    seeds = ("s1", "s2", "s3", "s4", "s5", "s6")
    for seed in seeds:
        r = archive / "runs" / "p000" / seed / "resume"
        r.mkdir(parents=True)
        (r / "config.toml").write_text("same\n")
        for name in ga.RESUME_GZIPPED:
            (r / (name + ".gz")).write_bytes(gzip.compress(b"archived " + name.encode()))
    here = {seed: out / "runs" / "p000" / seed for seed in seeds}

    def make(seed, config, **files):
        here[seed].mkdir(parents=True)
        (here[seed] / "config.toml").write_text(config)
        for name, data in files.items():
            (here[seed] / name.replace("_", ".")).write_bytes(data)

    further = b"archived timeseries.csv and more rows"
    make("s1", "same\n", checkpoint_bin=b"here", timeseries_csv=further)  # further along here
    make("s2", "changed study\n", checkpoint_bin=b"here")                  # begun under another config
    make("s3", "same\n", summary_json=b"{}")                               # finished here
    make("s4", "same\n", checkpoint_bin=b"here", timeseries_csv=b"short")  # less far along here
    make("s5", "old maximum\n", summary_json=b"{}")                        # an earlier run of the path
    ga.main(["restore", str(archive), str(out)])
    assert (here["s1"] / "checkpoint.bin").read_bytes() == b"here"
    assert (here["s1"] / "timeseries.csv").read_bytes() == further
    assert (here["s2"] / "checkpoint.bin").read_bytes() == b"here"
    assert (here["s3"] / "summary.json").read_bytes() == b"{}"
    for seed in ("s4", "s5", "s6"):
        assert sorted(os.listdir(here[seed])) == ["checkpoint.bin", "config.toml", "timeseries.csv"], seed
        assert (here[seed] / "checkpoint.bin").read_bytes() == b"archived checkpoint.bin"
        assert (here[seed] / "timeseries.csv").read_bytes() == b"archived timeseries.csv"
        assert (here[seed] / "config.toml").read_text() == "same\n"


def old_finished_and_new_in_progress(tmp_path, summary, tag):
    """An archive holding, at runs/p000/s1, a run finished under "old maximum" (this summary)
    and a resume/ of "new maximum" (files tag + name); returns archive, out and the run's path."""
    archive, out = tmp_path / "archive", tmp_path / "out"
    d = archive / "runs" / "p000" / "s1"
    (d / "resume").mkdir(parents=True)
    (d / "config.toml").write_text("old maximum\n")
    (d / "summary.json").write_text(summary)
    (d / "resume" / "config.toml").write_text("new maximum\n")
    for name in ga.RESUME_GZIPPED:
        (d / "resume" / (name + ".gz")).write_bytes(gzip.compress(tag + name.encode()))
    return archive, out, d


def test_a_finished_save_keeps_a_resume_of_another_config_and_drops_its_own(tmp_path):
    """Machine A finished a run under a study's old maximum; machine B began it again under the
    new one and saved it unfinished. A's next save must not delete B's checkpoint; the run
    finished under the new config drops it; a stale resume/ beside a finished run of its own
    config (a save cut short) is not restored."""
    archive, out, d = old_finished_and_new_in_progress(tmp_path, "{}\n", b"B ")
    a = out / "runs" / "p000" / "s1"
    a.mkdir(parents=True)
    (a / "config.toml").write_text("old maximum\n")
    (a / "summary.json").write_text("{}\n")
    ga.main(["save", str(out), str(archive)])
    assert (d / "resume" / "config.toml").read_text() == "new maximum\n"
    (a / "config.toml").write_text("new maximum\n")  # finished under the new maximum
    (a / "summary.json").write_text("{\"new\": 1}\n")
    ga.main(["save", str(out), str(archive)])
    assert not (d / "resume").exists() and (d / "summary.json").read_text() == "{\"new\": 1}\n"
    # A stale resume/ of the finished run's own config: the finished run is what goes back.
    (d / "resume").mkdir()
    (d / "resume" / "config.toml").write_text("new maximum\n")
    assert ga.archived_unfinished_runs(str(archive)) == []
    shutil.rmtree(out)
    ga.main(["restore", str(archive), str(out)])
    assert sorted(os.listdir(a)) == ["config.toml", "summary.json"]


def test_a_finished_save_drops_a_resume_of_another_config_saved_before_it_finished(tmp_path):
    """A run saved in progress at a stop (under the study's old maximum); the study changed, the
    run began again under the new maximum and finished. Its finished save must drop the stale
    resume/ (saved before the run finished), or restore would put the old checkpoint back in
    place of the finished run. A resume/ saved after the finish is newer work and stays."""
    out, archive = tmp_path / "out", tmp_path / "archive"
    run = out / "runs" / "p000" / "s1"
    run.mkdir(parents=True)
    for name in ("config.toml", "checkpoint.bin", "timeseries.csv"):
        (run / name).write_text("old maximum\n")
    ga.main(["save", "--unfinished", str(out), str(archive)])
    d = archive / "runs" / "p000" / "s1"
    assert (d / "resume" / ga.SAVED_AT).exists()
    stamp = (d / "resume" / ga.SAVED_AT).read_text()
    # Begun again under the new maximum and finished, a little later.
    for name in ("checkpoint.bin", "timeseries.csv"):
        (run / name).unlink()
    (run / "config.toml").write_text("new maximum\n")
    (run / "summary.json").write_text("{}\n")
    saved = calendar.timegm(time.strptime(stamp.strip(), ga.SAVED_AT_FORMAT))
    os.utime(run / "summary.json", (saved + 60, saved + 60))
    ga.main(["save", str(out), str(archive)])
    assert not (d / "resume").exists() and ga.archived_unfinished_runs(str(archive)) == []
    shutil.rmtree(out)
    ga.main(["restore", str(archive), str(out)])
    assert sorted(os.listdir(run)) == ["config.toml", "summary.json"]
    assert (run / "config.toml").read_text() == "new maximum\n"
    # The other order: a resume/ of another config saved after this run finished stays.
    (d / "resume").mkdir()
    (d / "resume" / "config.toml").write_text("newer maximum\n")
    (d / "resume" / ga.SAVED_AT).write_text(time.strftime(ga.SAVED_AT_FORMAT, time.gmtime(saved + 120)) + "\n")
    ga.main(["save", str(out), str(archive)])
    assert (d / "resume" / "config.toml").read_text() == "newer maximum\n"


def test_a_run_writing_snapshots_is_not_saved_unfinished(tmp_path):
    run = tmp_path / "out" / "runs" / "p000" / "s1"
    (run / "snapshots").mkdir(parents=True)
    for name in ("config.toml", "checkpoint.bin", "timeseries.csv"):
        (run / name).write_text("x\n")
    ga.main(["save", "--unfinished", str(tmp_path / "out"), str(tmp_path / "archive")])
    assert not (tmp_path / "archive").exists() or ga.archived_unfinished_runs(str(tmp_path / "archive")) == []


def test_an_unfinished_run_beside_an_older_finished_one_is_the_one_restored(tmp_path):
    """A study changed its maximum: the archive holds the old finished run and, saved at a stop,
    the new run in progress at the same path. Restore puts back the run in progress (the
    newer work), and a save of it, finished, replaces both."""
    archive, out, d = old_finished_and_new_in_progress(tmp_path, "{\"old\": true}\n", b"new ")
    assert ga.archived_unfinished_runs(str(archive)) == ["runs/p000/s1"]
    ga.main(["restore", str(archive), str(out)])
    here = out / "runs" / "p000" / "s1"
    assert sorted(os.listdir(here)) == ["checkpoint.bin", "config.toml", "timeseries.csv"]
    assert (here / "config.toml").read_text() == "new maximum\n"
    # Saved again unfinished: the same bytes, nothing rewritten, no temporary directory left.
    ga.main(["save", "--unfinished", str(out), str(archive)])
    assert sorted(os.listdir(d)) == ["config.toml", "resume", "summary.json"]
    # It finishes: the finished save replaces the old run and drops the resume/.
    (here / "summary.json").write_text("{\"new\": true}\n")
    ga.main(["save", "--unfinished", str(out), str(archive)])
    assert (d / "summary.json").read_text() == "{\"new\": true}\n"
    assert (d / "config.toml").read_text() == "new maximum\n"
    assert "resume" not in os.listdir(d) and ga.archived_unfinished_runs(str(archive)) == []


def test_a_run_finished_by_another_build_drops_its_resume(tmp_path):
    """The chain moved to a new build: a run saved in progress by the old one (its config.toml
    headed by the old build's comment line) ran again from t = 0 and finished under the new one.
    Its finished save must drop the old resume/, and restore must put back the finished run: the
    two configs differ in their header only, so they are one run (as for granseg's own reuse)."""
    body = "[run]\nseed = 1\n"
    archive, out = tmp_path / "archive", tmp_path / "out"
    d = archive / "runs" / "p000" / "s1"
    (d / "resume").mkdir(parents=True)
    (d / "resume" / "config.toml").write_text("# written by granseg (git old)\n# bitwise\n" + body)
    for name in ga.RESUME_GZIPPED:
        (d / "resume" / (name + ".gz")).write_bytes(gzip.compress(name.encode()))
    run = out / "runs" / "p000" / "s1"
    run.mkdir(parents=True)
    (run / "config.toml").write_text("# written by granseg (git new)\n# bitwise\n" + body)
    (run / "summary.json").write_text("{\"new\": 1}\n")
    # Before the save, restore would already prefer the finished run at that path.
    assert ga.same_run_config((d / "resume" / "config.toml").read_bytes(), (run / "config.toml").read_bytes())
    assert not ga.same_run_config(b"# a\n" + body.encode(), b"# a\n[run]\nseed = 2\n")
    ga.main(["save", str(out), str(archive)])
    assert not (d / "resume").exists() and ga.archived_unfinished_runs(str(archive)) == []
    # A resume/ left beside it anyway (a save cut short) is the stale one: the finished run goes back.
    (d / "resume").mkdir()
    (d / "resume" / "config.toml").write_text("# written by granseg (git old)\n" + body)
    assert ga.archived_unfinished_runs(str(archive)) == []
    shutil.rmtree(out)
    ga.main(["restore", str(archive), str(out)])
    assert sorted(os.listdir(run)) == ["config.toml", "summary.json"]


def test_restore_of_a_resume_from_another_build(tmp_path):
    """An archived resume/ of build X beside OUT's run of the same config by build Y: a finished
    run in OUT stays (one run, whatever the header), and so does a checkpoint of Y in OUT even
    when X's series is longer (X's checkpoint would not resume with Y's binary)."""
    body = "[run]\nseed = 1\n"
    archive, out = tmp_path / "archive", tmp_path / "out"
    d = archive / "runs" / "p000" / "s1" / "resume"
    d.mkdir(parents=True)
    (d / "config.toml").write_text("# granseg (git X)\n" + body)
    (d / "checkpoint.bin.gz").write_bytes(gzip.compress(b"X checkpoint"))
    (d / "timeseries.csv.gz").write_bytes(gzip.compress(b"t\n" + b"1\n" * 100))
    run = out / "runs" / "p000" / "s1"
    run.mkdir(parents=True)
    (run / "config.toml").write_text("# granseg (git Y)\n" + body)
    (run / "summary.json").write_text("{}\n")
    ga.main(["restore", str(archive), str(out)])
    assert sorted(os.listdir(run)) == ["config.toml", "summary.json"]
    (run / "summary.json").unlink()
    (run / "checkpoint.bin").write_bytes(b"Y checkpoint")
    (run / "timeseries.csv").write_bytes(b"t\n1\n")  # shorter than X's
    ga.main(["restore", str(archive), str(out)])
    assert (run / "checkpoint.bin").read_bytes() == b"Y checkpoint"
    assert (run / "config.toml").read_text().startswith("# granseg (git Y)")
