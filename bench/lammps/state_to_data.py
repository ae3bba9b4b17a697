#!/usr/bin/env python3
"""Write a LAMMPS data file (atom_style sphere) from a granseg particle state CSV.

Usage: state_to_data.py STATE.csv CONFIG.toml OUT.data

STATE.csv is a granseg final_state.csv (columns x,y,z,vx,vy,vz,wx,wy,wz, SI units).
CONFIG.toml is the resolved config.toml of the granseg run that wrote it: the radius,
density and cell size come from there, so both codes use the same numbers.

atom_style sphere data lines (LAMMPS read_data):
  Atoms:      atom-ID atom-type diameter density x y z
  Velocities: atom-ID vx vy vz wx wy wz
LAMMPS computes each mass as 4/3 pi (diameter/2)^3 density, the same m as granseg.
Numbers are written with 17 significant digits, so the state is carried over exactly.
"""
import csv
import sys
import tomllib


def main() -> int:
    if len(sys.argv) != 4:
        print(__doc__, file=sys.stderr)
        return 2
    state_path, config_path, out_path = sys.argv[1:]
    with open(config_path, "rb") as f:
        cfg = tomllib.load(f)
    if cfg["cell"]["kind"] != "single":
        print("state_to_data: only the single cell is supported", file=sys.stderr)
        return 2
    radius = cfg["particles"]["radius"]
    density = cfg["particles"]["density"]
    length = cfg["cell"]["length"]
    width = cfg["cell"]["width"]
    height = cfg["cell"]["height"]
    amplitude = cfg["drive"]["amplitude"]

    with open(state_path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        print(f"state_to_data: no particles in {state_path}", file=sys.stderr)
        return 2

    # The simulation box only has to contain every centre (boundary f f f: an atom outside it is
    # lost); the walls are the fix wall/gran planes. Margin 2R beyond the walls, and the piston's
    # outermost position L + A in x.
    margin = 2.0 * radius
    g = lambda v: format(float(v), ".17g")
    with open(out_path, "w") as out:
        out.write(f"LAMMPS data file from granseg state {state_path}\n\n")
        out.write(f"{len(rows)} atoms\n1 atom types\n\n")
        out.write(f"{g(-margin)} {g(length + amplitude + margin)} xlo xhi\n")
        out.write(f"{g(-margin)} {g(width + margin)} ylo yhi\n")
        out.write(f"{g(-margin)} {g(height + margin)} zlo zhi\n\n")
        out.write("Atoms # sphere\n\n")
        for i, r in enumerate(rows, start=1):
            out.write(f"{i} 1 {g(2.0 * radius)} {g(density)} {g(r['x'])} {g(r['y'])} {g(r['z'])}\n")
        out.write("\nVelocities\n\n")
        for i, r in enumerate(rows, start=1):
            out.write(f"{i} {g(r['vx'])} {g(r['vy'])} {g(r['vz'])} {g(r['wx'])} {g(r['wy'])} {g(r['wz'])}\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
