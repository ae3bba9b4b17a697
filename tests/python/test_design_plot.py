"""The design figures of python/granseg_plot.py (granseg design DIR --out DIR) on a small synthetic
design directory: 2 drives x 3 N x 2 windows, one drive all infeasible with empty model fields,
censored tau, one confirmed candidate and a confirm.csv with one seed's empty standard error and a
censored DEM tau. Needs only matplotlib (no build):

    python3 -m pytest -q tests/python/test_design_plot.py
"""
import csv
import importlib.util
import json
import os

# Loaded from its file: putting python/ on sys.path would make `import granseg` find the source
# package (without the built extension) for test_module.py, collected after this file.
_spec = importlib.util.spec_from_file_location(
    "granseg_plot", os.path.join(os.path.dirname(__file__), "..", "..", "python", "granseg_plot.py"))
gp = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(gp)

DESIGN_HEADER = ["candidate", "drive", "N", "window_center", "drive_frequency", "drive_amplitude", "gamma", "gravity",
                 "model_eps", "model_eps_stderr", "model_tau", "model_tau_stderr", "model_tau_censored",
                 "model_eps_at_T", "model_eps_at_T_stderr", "model_time_to_eps", "model_time_to_eps_stderr",
                 "feasible", "reason", "rank", "confirmed"]
CONFIRM_HEADER = ["candidate", "rank", "N", "window_center", "drive_frequency", "drive_amplitude", "gamma", "gravity",
                  "seeds", "dem_segregated", "dem_not_segregated", "dem_not_resolved", "dem_eps_at_T",
                  "dem_eps_at_T_stderr", "dem_eps_raw", "dem_eps_raw_stderr", "dem_tau", "dem_tau_kind",
                  "dem_tau_lower_bound", "model_eps_at_T", "model_eps_at_T_stderr", "model_tau", "model_tau_stderr",
                  "agreement"]


def write_csv(path, header, rows):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        for r in rows:
            w.writerow([r.get(h, "") for h in header])


def design_rows():
    rows = []
    k = 0
    # Drive 1: 7 Hz, 2 mm, zero gravity, all within limits.
    model = {  # (N, window mm): (eps, tau, censored, eps_at_T, feasible, rank, confirmed)
        (1600, 20): (0.0, "", "", 0.0, 1, 4, 0),            # not segregated
        (1600, 40): (0.12, 300.0, 1, 0.05, 1, 3, 0),         # censored, tau given as the horizon
        (2400, 20): (0.31, 45.0, 0, 0.30, 1, 1, 1),          # the best, confirmed
        (2400, 40): (0.25, 80.0, 0, 0.22, 1, 2, 0),
        (3200, 20): (0.35, "", "", 0.10, 0, "", 0),          # segregated, empty tau: censored; infeasible
        (3200, 40): (0.33, 30.0, 0, 0.33, 0, "", 0),
    }
    for (n, wmm), (eps, tau, cens, epsT, feas, rank, conf) in sorted(model.items()):
        rows.append(dict(candidate=f"c{k:03d}", drive="f7Hz_A2mm_g0", N=n, window_center=wmm * 1e-3,
                         drive_frequency=7, drive_amplitude=0.002, gamma=0.394, gravity=0,
                         model_eps=eps, model_eps_stderr=0.01, model_tau=tau, model_tau_stderr=5 if tau else "",
                         model_tau_censored=cens, model_eps_at_T=epsT, model_eps_at_T_stderr=0.01,
                         model_time_to_eps="", model_time_to_eps_stderr="", feasible=feas,
                         reason="" if feas else "N exceeds the flight's particle budget, 3000",
                         rank=rank, confirmed=conf))
        k += 1
    # Drive 2: Gamma too large, every model field empty.
    for n in (1600, 2400, 3200):
        for wmm in (20, 40):
            rows.append(dict(candidate=f"c{k:03d}", drive="f30Hz_A5mm_g9.81", N=n, window_center=wmm * 1e-3,
                             drive_frequency=30, drive_amplitude=0.005, gamma=18.1, gravity=9.81, feasible=0,
                             reason="Gamma = 18.1 exceeds the shaker's limit, 10", confirmed=0))
            k += 1
    return rows


def make_design_dir(path, confirm=True):
    os.makedirs(path, exist_ok=True)
    write_csv(os.path.join(path, "design.csv"), DESIGN_HEADER, design_rows())
    with open(os.path.join(path, "summary.json"), "w") as f:
        json.dump({"kind": "design", "time_limit": 20.0, "objective": "eps_at_T"}, f)
    if confirm:
        write_csv(os.path.join(path, "confirm.csv"), CONFIRM_HEADER, [
            dict(candidate="c002", rank=1, N=2400, window_center=0.02, drive_frequency=7, drive_amplitude=0.002,
                 gamma=0.394, gravity=0, seeds=1, dem_segregated=0, dem_not_segregated=0, dem_not_resolved=1,
                 dem_eps_at_T=0.27, dem_eps_at_T_stderr="", dem_eps_raw=0.28, dem_eps_raw_stderr="",
                 dem_tau="", dem_tau_kind="lower_bound", dem_tau_lower_bound=20.0, model_eps_at_T=0.30,
                 model_eps_at_T_stderr=0.01, model_tau=45.0, model_tau_stderr=5.0, agreement="not resolved"),
            dict(candidate="c003", rank=2, N=2400, window_center=0.04, drive_frequency=7, drive_amplitude=0.002,
                 gamma=0.394, gravity=0, seeds=3, dem_segregated=3, dem_not_segregated=0, dem_not_resolved=0,
                 dem_eps_at_T=0.20, dem_eps_at_T_stderr=0.02, dem_eps_raw=0.21, dem_eps_raw_stderr=0.02,
                 dem_tau=70.0, dem_tau_kind="median", dem_tau_lower_bound="", model_eps_at_T=0.22,
                 model_eps_at_T_stderr=0.01, model_tau=80.0, model_tau_stderr=6.0, agreement="agrees"),
        ])
    return path


def assert_png(path):
    assert os.path.isfile(path), path
    assert os.path.getsize(path) > 1000, path
    with open(path, "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n"


def test_plot_design_writes_one_figure_per_drive_and_confirm(tmp_path):
    d = make_design_dir(str(tmp_path / "design"))
    written = gp.plot_design(d)
    fig_dir = os.path.join(d, "figures")
    expected = [os.path.join(fig_dir, n) for n in
                ("design_f7Hz_A2mm_g0.png", "design_f30Hz_A5mm_g9.81.png", "confirm.png")]
    assert sorted(written) == sorted(expected)
    for p in expected:
        assert_png(p)


def test_main_takes_a_design_dir(tmp_path, capsys):
    d = make_design_dir(str(tmp_path / "design"), confirm=False)
    assert gp.main(["granseg_plot.py", d]) == 0
    out, err = capsys.readouterr()
    assert f"granseg plot: wrote {os.path.join(d, 'figures', 'design_f7Hz_A2mm_g0.png')}" in out
    assert "confirm.png" not in out and "skipping figures/confirm.png" in err
    assert_png(os.path.join(d, "figures", "design_f30Hz_A5mm_g9.81.png"))
    assert not os.path.exists(os.path.join(d, "figures", "confirm.png"))


def test_only_a_design_dir_is_a_design(tmp_path):
    d = make_design_dir(str(tmp_path / "design"))
    assert gp.is_design_dir(d)
    os.remove(os.path.join(d, "design.csv"))
    assert not gp.is_design_dir(d)
    # design.csv beside a summary.json of another kind (or none) is not a design either.
    other = make_design_dir(str(tmp_path / "other"))
    with open(os.path.join(other, "summary.json"), "w") as f:
        json.dump({"kind": "run"}, f)
    assert not gp.is_design_dir(other)
    os.remove(os.path.join(other, "summary.json"))
    assert not gp.is_design_dir(other)
    # A design dir without design.csv is not plotted as a design (main falls through: no figures/).
    assert gp.main(["granseg_plot.py", d]) == 0
    assert not os.path.exists(os.path.join(d, "figures"))


def test_feasible_outline_one_cell():
    # Row 0 column 1 feasible: the cell x in [1, 2], y in [0, 1], its 4 edges.
    segments = gp.feasible_outline([[0, 1], [0, 0]])
    assert segments == sorted([((1, 0), (2, 0)), ((1, 1), (2, 1)), ((1, 0), (1, 1)), ((2, 0), (2, 1))])


def test_feasible_outline_shapes():
    assert gp.feasible_outline([[0, 0], [0, 0]]) == []
    # All feasible: the grid's border only, no inner edges.
    assert len(gp.feasible_outline([[1, 1], [1, 1]])) == 8
    assert ((1, 0), (1, 1)) not in gp.feasible_outline([[1, 1], [1, 1]])
    # Two feasible cells side by side: 6 edges, the shared one not among them.
    two = gp.feasible_outline([[1, 1], [0, 0]])
    assert len(two) == 6 and ((1, 0), (1, 1)) not in two
    # Ragged rows (a missing candidate) count as infeasible.
    assert len(gp.feasible_outline([[1], [1, 1]])) == 8
