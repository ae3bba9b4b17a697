"""python/granseg_archive.py: a sweep's finished runs saved, the sweep's directory deleted (a new
machine), the runs restored and the same sweep run again: it must reuse every run (none run
again) and write the same results.csv, byte for byte. Needs build/granseg:

    python3 -m pytest -q tests/python/test_archive.py
"""
import gzip
import importlib.util
import os
import shutil
import subprocess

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
