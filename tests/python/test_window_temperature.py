"""python/granseg_window_temperature.py and granseg_plot.read_vtk_blocks on hand-written
snapshots whose temperatures follow from the velocities by hand."""
import json
import os
import sys

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "python"))
import granseg_plot  # noqa: E402
import granseg_window_temperature as gwt  # noqa: E402


def write_vtk(path, t, points, velocities, wrap=False):
    lines = ["# vtk DataFile Version 3.0", f"granseg t={t}", "ASCII", "DATASET POLYDATA",
             f"POINTS {len(points)} double"]
    flat = [f"{v}" for p in points for v in p]
    if wrap:  # the format allows values to continue on the next line
        lines += [" ".join(flat[k:k + 2]) for k in range(0, len(flat), 2)]
    else:
        lines += [" ".join(f"{v}" for v in p) for p in points]
    lines += [f"POINT_DATA {len(points)}", "SCALARS radius double 1", "LOOKUP_TABLE default"]
    lines += ["0.0005"] * len(points)
    lines += ["VECTORS velocity double"] + [" ".join(f"{v}" for v in u) for u in velocities]
    lines += ["VECTORS angular_velocity double"] + ["0 0 0"] * len(points)
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def make_run(tmp_path, name, geometry, snaps, config=""):
    d = tmp_path / name
    (d / "snapshots").mkdir(parents=True)
    (d / "summary.json").write_text(json.dumps({"geometry": geometry}))
    (d / "config.toml").write_text(config)
    index = ["time,file"]
    for k, (t, pts, vel) in enumerate(snaps):
        rel = f"snapshots/snapshot_{k:06d}.vtk"
        write_vtk(d / rel, t, pts, vel, wrap=(k == len(snaps) - 1))
        index.append(f"{t},{rel}")
    (d / "snapshots" / "snapshot_index.csv").write_text("\n".join(index) + "\n")
    return str(d)


def test_read_vtk_blocks_reads_points_and_every_block(tmp_path):
    write_vtk(tmp_path / "a.vtk", 1.0, [[1, 2, 3], [4, 5, 6]], [[0.1, 0, 0], [0, 0.2, 0]], wrap=True)
    b = granseg_plot.read_vtk_blocks(tmp_path / "a.vtk")
    assert b["points"] == [[1, 2, 3], [4, 5, 6]]
    assert b["radius"] == [0.0005, 0.0005]
    assert b["velocity"] == [[0.1, 0, 0], [0, 0.2, 0]]
    assert granseg_plot.read_vtk_particles(tmp_path / "a.vtk") == ([[1, 2, 3], [4, 5, 6]], [0.0005, 0.0005])


def test_double_cell_groups_dense_first_and_the_window_region(tmp_path):
    """Divider at y = 25 mm, window x in [14, 26] mm, depth 5 mm. Compartment 1 (y < 25 mm):
    three particles, one next to the window (x 20, y 22 mm) at speed 0.3, two far from it at
    0.3 and 0.6; compartment 2: one next to the window (y 27 mm) at 0.6 and one beside the
    opening's x range (x 30 mm). T = mean |v|^2 / 3 by hand. A later snapshot with the roles
    swapped (compartment 2 the denser) still lists the denser first."""
    geo = {"kind": "double", "length": 0.08, "width": 0.025, "window_center": 0.020, "window_width": 0.012}
    pts = [[0.020, 0.022, 0.01], [0.050, 0.010, 0.01], [0.060, 0.005, 0.01], [0.020, 0.027, 0.01],
           [0.030, 0.027, 0.01]]
    vel = [[0.3, 0, 0], [0, 0.3, 0], [0, 0, 0.6], [0.6, 0, 0], [0, 0.6, 0]]
    swapped = [[x, 0.050 - y, z] for x, y, z in pts]  # mirror in the divider's plane
    run = make_run(tmp_path, "d", geo, [(0.5, pts, vel), (3.0, pts, vel), (4.0, swapped, vel)])
    snaps = gwt.snapshot_rows(run, 1.0, 0.005, "x20mm")
    assert len(snaps) == 2  # the snapshot before --after is left out
    for dense, dilute in snaps:
        assert dense[0] == "dense" and dense[1] == 3 and dense[3] == 1
        assert dense[2] == pytest.approx((0.09 + 0.09 + 0.36) / 3 / 3)
        assert dense[4] == pytest.approx(0.09 / 3)
        assert dilute[0] == "dilute" and dilute[1] == 2 and dilute[3] == 1
        assert dilute[2] == pytest.approx(0.36 / 3) and dilute[4] == pytest.approx(0.36 / 3)


def test_a_thick_divider_splits_the_compartments_at_its_mid_plane(tmp_path):
    """With a 2 mm divider the compartments meet at y = W + 1 mm: a centre at 25.5 mm is in
    compartment 1 and next to the window on its side; at 26.5 mm in compartment 2."""
    geo = {"kind": "double", "length": 0.08, "width": 0.025, "divider_thickness": 0.002,
           "window_center": 0.020, "window_width": 0.012}
    pts = [[0.020, 0.0255, 0.01], [0.050, 0.010, 0.01], [0.020, 0.0265, 0.01]]
    vel = [[0.3, 0, 0], [0.3, 0, 0], [0.6, 0, 0]]
    run = make_run(tmp_path, "t", geo, [(0.0, pts, vel)])
    dense, dilute = gwt.snapshot_rows(run, 0.0, 0.005, "x20mm")[0]
    assert (dense[1], dense[3]) == (2, 1) and dense[4] == pytest.approx(0.09 / 3)
    assert (dilute[1], dilute[3]) == (1, 1) and dilute[4] == pytest.approx(0.36 / 3)


def test_single_cell_uses_its_virtual_window_on_the_side_wall(tmp_path):
    """The near slab runs from R (where a centre meets the wall) to R + 5 mm: a centre at
    5.3 mm counts with R = 0.5 mm; one at 20 mm or outside the window's x range does not."""
    config = ('[particles]\nradius = 0.0005\n[[virtual_windows]]\nname = "x20mm"\ncenter = 0.020\n'
              'width = 0.012\n')
    pts = [[0.020, 0.002, 0.01], [0.020, 0.0053, 0.01], [0.020, 0.020, 0.01], [0.040, 0.002, 0.01]]
    vel = [[0.3, 0, 0], [0.3, 0, 0], [0, 0.6, 0], [0, 0, 0.6]]
    run = make_run(tmp_path, "s", {"kind": "single"}, [(0.0, pts, vel)], config)
    (cell,) = gwt.snapshot_rows(run, 0.0, 0.005, "x20mm")[0]
    assert cell[1] == 4 and cell[3] == 2
    assert cell[4] == pytest.approx(0.09 / 3)
    with pytest.raises(SystemExit):
        gwt.snapshot_rows(run, 0.0, 0.005, "x99mm")


def test_main_prints_means_over_snapshots_with_their_errors(tmp_path, capsys):
    """Two snapshots whose one particle moves at 0.3 and 0.6: T = 0.03 and 0.12, mean 0.075,
    standard error of the mean |0.12 - 0.03| / 2 = 0.045."""
    config = '[particles]\nradius = 0.0005\n[[virtual_windows]]\nname = "x20mm"\ncenter = 0.020\nwidth = 0.012\n'
    run = make_run(tmp_path, "m", {"kind": "single"},
                   [(0.0, [[0.02, 0.002, 0.01]], [[0.3, 0, 0]]), (1.0, [[0.02, 0.002, 0.01]], [[0.6, 0, 0]])], config)
    assert gwt.main([run]) == 0
    row = capsys.readouterr().out.strip().splitlines()[-1].split("|")
    assert row[2].strip() == "cell" and row[3].strip() == "2"
    assert row[5].strip() == "0.075 ± 0.045" and row[7].strip() == "0.075 ± 0.045"


def test_a_data_block_before_points_is_an_error(tmp_path):
    (tmp_path / "bad.vtk").write_text("# vtk DataFile Version 3.0\nx\nASCII\nDATASET POLYDATA\n"
                                      "VECTORS velocity double\n0 0 0\nPOINTS 1 double\n0 0 0\n")
    with pytest.raises(ValueError):
        granseg_plot.read_vtk_blocks(tmp_path / "bad.vtk")
