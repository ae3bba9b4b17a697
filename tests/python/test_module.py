"""`import granseg`: configs validated as the CLI validates them, runs equal to the CLI's
bitwise, a System stepped by hand equal to a run. Needs the module built (build/python on
PYTHONPATH, as scripts/test.sh sets it); skipped where pybind11 was not found."""
import math
import os
import subprocess

import numpy as np
import pytest

granseg = pytest.importorskip("granseg")

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CLI = os.path.join(ROOT, "build", "granseg")
SINGLE = os.path.join(ROOT, "scenarios", "single_cell.toml")
# A run of a few hundred steps: small enough for the test suite, long enough for contacts.
SMALL = {"particles.count": 60, "run.duration": 0.02, "run.progress_interval": 0, "run.output_interval": 0.005}


def small_config():
    cfg = granseg.Config.from_file(SINGLE)
    for k, v in SMALL.items():
        cfg[k] = v
    return cfg


def test_config_errors_name_the_key_and_value():
    with pytest.raises(granseg.ConfigError) as e:
        granseg.Config({"particles": {"radius": -1.0}})
    assert e.value.key == "particles.radius"
    assert "-1" in e.value.message
    cfg = granseg.Config()
    with pytest.raises(granseg.ConfigError) as e:
        cfg["contact.particle.restitution"] = 1.5
    assert e.value.key == "contact.particle.restitution"
    with pytest.raises(granseg.ConfigError) as e:
        cfg["run.durration"] = 1.0  # misspelt
    assert "run.durration" in str(e.value)
    # A refused value is not kept.
    assert cfg["contact.particle.restitution"] == 0.8


def test_config_overrides_defaults_and_resolution():
    cfg = granseg.Config.from_file(SINGLE)
    cfg["drive.frequency"] = 20
    assert cfg["drive.frequency"] == 20
    resolved = cfg.resolved()
    assert resolved["drive"]["frequency"] == 20
    assert resolved["run"]["dt"] > 0  # derived
    assert 'frequency = 20' in cfg.to_toml()


def test_run_into_a_directory_equals_the_cli_run_bitwise(tmp_path):
    if not os.path.exists(CLI):
        pytest.skip("build/granseg not built")
    run = granseg.run(small_config(), out=tmp_path / "py", progress=False)
    sets = [a for k, v in SMALL.items() for a in ("--set", f"{k}={v}")]
    subprocess.run([CLI, "run", SINGLE, "--out", str(tmp_path / "cli"), *sets], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    for name in ("final_state.csv", "timeseries.csv", "profile.csv"):
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    assert run.summary["N"] == 60
    assert run.final_state.shape == (60, 9)


def test_run_in_memory_gives_the_tables_as_arrays():
    run = granseg.run(small_config(), progress=False)
    profile = run.profile
    fractions = np.asarray(profile["fraction"])
    assert fractions.shape == (20,)
    assert abs(fractions.sum() - 1.0) < 1e-6  # every particle in one slab (CSV rounds to 1e-9 each)
    ts = run.timeseries
    assert abs(np.asarray(ts["t"])[-1] - 0.02) <= run.summary["dt"]  # the run ends on a whole step
    assert run.segregation is None  # a single cell
    assert run.dir is None
    assert run.config["particles.count"] == 60


def test_system_stepped_by_hand_equals_the_run(tmp_path):
    cfg = small_config()
    run = granseg.run(cfg, out=tmp_path / "run", progress=False)
    system = granseg.System(cfg)
    seen = []
    steps = run.summary["steps"]
    system.advance(steps, callback=lambda s: seen.append(s.step), every=100)
    assert seen[0] == 100 and seen[-1] == steps
    order = np.argsort(system.ids)
    state = np.hstack([system.positions, system.velocities, system.angular_velocities])[order]
    assert np.array_equal(state, run.final_state)
    assert not system.positions.flags.writeable
    e = system.energies()
    assert e["kinetic_translational"] > 0 and e["dissipated"] > 0


def test_load_reads_a_run_directory(tmp_path):
    granseg.run(small_config(), out=tmp_path / "r", progress=False)
    loaded = granseg.load(tmp_path / "r")
    assert isinstance(loaded, granseg.Run)
    assert loaded.summary["N"] == 60
    with pytest.raises(FileNotFoundError):
        granseg.load(tmp_path)


def test_ctrl_c_stops_the_run_with_a_checkpoint(tmp_path):
    """SIGINT (Ctrl-C, a notebook's interrupt) during granseg.run: KeyboardInterrupt, and the
    run directory holds a checkpoint that `granseg run --resume` continues from."""
    import signal
    import sys
    import time
    out = tmp_path / "r"
    code = (
        "import sys, granseg\n"
        f"cfg = granseg.Config.from_file({SINGLE!r})\n"
        "cfg['run.duration'] = 600.0\n"
        "cfg['run.checkpoint_interval'] = 0\n"
        "try:\n"
        f"    granseg.run(cfg, out={str(out)!r}, progress=False)\n"
        "except KeyboardInterrupt:\n"
        "    sys.exit(7)\n")
    env = dict(os.environ, PYTHONPATH=os.path.dirname(os.path.dirname(granseg.__file__)))
    p = subprocess.Popen([sys.executable, "-c", code], env=env, stderr=subprocess.PIPE)
    deadline = time.time() + 60
    while not (out / "config.toml").exists() and time.time() < deadline:  # the run is stepping
        time.sleep(0.05)
    time.sleep(0.5)
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 7, err.decode()
    assert (out / "checkpoint.bin").exists()
    assert not (out / "summary.json").exists()


def test_flux_model_equals_the_cli_model(tmp_path):
    """granseg.flux_model on the committed 10 Hz table against `granseg model` on the same."""
    if not os.path.exists(CLI):
        pytest.skip("build/granseg not built")
    table = os.path.join(ROOT, "docs", "flux_10hz.csv")
    m = granseg.flux_model(table, 1600, window="x20mm", duration=200.0)
    subprocess.run([CLI, "model", "--flux", table, "--window", "x20mm", "--total", "1600", "--duration", "200",
                    "--out", str(tmp_path / "m")], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    cli = granseg.load(tmp_path / "m")
    # The CLI writes N_1 to 15 significant digits.
    np.testing.assert_allclose(m["N_1"], np.asarray(cli["timeseries"]["N_1"]), rtol=1e-14, atol=0)
    assert m["critical_total_N"] == pytest.approx(cli["summary"]["critical_total_N"], rel=1e-12)
    assert m["segregation"]["verdict"] == cli["summary"]["segregation"]["verdict"]
    with pytest.raises(granseg.ConfigError):
        granseg.flux_model(table, 1e6, window="x20mm")


def test_segregation_of_a_series_is_the_runs_own(tmp_path):
    """granseg.segregation on a double-cell run's eps_1(t) gives the run's summary.json block."""
    cfg = granseg.Config({"cell": {"kind": "double"}, "particles": {"count": 200},
                          "run": {"duration": 0.5, "progress_interval": 0, "output_interval": 0.01}})
    run = granseg.run(cfg, out=tmp_path / "d", progress=False)
    ts = run.timeseries
    crossings = ts["crossings_12"][-1] + ts["crossings_21"][-1]
    again = granseg.segregation(np.asarray(ts["t"]), np.asarray(ts["eps_1"]), 200, crossings)
    # The same analysis of the series as written (timeseries.csv rounds to 10 digits).
    assert again.keys() == run.segregation.keys()
    for key, value in run.segregation.items():
        if isinstance(value, float):
            assert again[key] == pytest.approx(value, rel=1e-6, abs=1e-12), key
        else:
            assert again[key] == value, key


def test_segregation_tau_definition_options_on_an_analytic_rise():
    """tau_level and tau_window replace the brief's tau (90 %, centred 5 s mean): on
    eps_1 = E (1 - exp(-t/T)) with window 0 the level L eps is first reached at
    t = -T ln(1 - L eps / E) (eps: the last quarter's mean, a hair below E), to one sample."""
    t = np.arange(0.0, 300.0 + 1e-9, 0.05)
    big, rise = 0.4, 20.0
    series = big * (1.0 - np.exp(-t / rise))
    for level in (0.5, 1.0 - math.exp(-1.0), 0.9):
        seg = granseg.segregation(t, series, 2400, tau_level=level, tau_window=0.0)
        assert seg["verdict"] == "segregated"
        exact = -rise * math.log(1.0 - level * seg["eps"] / big)
        assert exact - 1e-9 <= seg["tau"] <= exact + 0.05 + 1e-9, (level, seg["tau"], exact)
    # The defaults are the brief's: a 5 s centred mean of a concave rise lags the series itself.
    default = granseg.segregation(t, series, 2400)
    assert default["tau"] == granseg.segregation(t, series, 2400, tau_level=0.9, tau_window=5.0)["tau"]
    assert default["tau"] > granseg.segregation(t, series, 2400, tau_level=0.9, tau_window=0.0)["tau"]
    with pytest.raises(ValueError):
        granseg.segregation(t, series, 2400, tau_level=1.5)
