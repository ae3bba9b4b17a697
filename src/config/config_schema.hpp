#pragma once
// The one declaration of every config key: path, meaning, allowed values. Visitors (reader,
// writer, reference generator in config.cpp) walk it; nothing else lists keys.
#include <limits>
#include <tuple>
#include <string>
#include <vector>

#include "config/config.hpp"

namespace granseg {

// Allowed values of one key, checked on read and printed in the reference.
struct Rule {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;
  std::vector<std::string> choices;  // for strings; empty = any

  static Rule any() { return {}; }
  static Rule positive() { Rule r; r.lo = 0; r.lo_open = true; return r; }
  static Rule non_negative() { Rule r; r.lo = 0; return r; }
  static Rule range(double lo, double hi, bool lo_open = false, bool hi_open = false) {
    Rule r; r.lo = lo; r.hi = hi; r.lo_open = lo_open; r.hi_open = hi_open; return r;
  }
  static Rule one_of(std::vector<std::string> c) { Rule r; r.choices = std::move(c); return r; }
};

template <class V>
void visit_contact(V& v, const std::string& prefix, ContactMaterialConfig& m, const char* what) {
  v.value(prefix + ".stiffness", m.stiffness, std::string("normal spring stiffness k_n of ") + what + " contacts [N/m]",
          Rule::positive());
  v.value(prefix + ".restitution", m.restitution, std::string("coefficient of restitution e of ") + what + " contacts",
          Rule::range(0.0, 1.0, true, false));
  v.value(prefix + ".friction", m.friction, std::string("Coulomb friction coefficient mu of ") + what + " contacts",
          Rule::non_negative());
  v.value(prefix + ".tangential_damping", m.tangential_damping,
          std::string("viscous tangential coefficient gamma_t of ") + what + " contacts [kg/s]; default gamma_n/2",
          Rule::non_negative());
}

template <class V>
void visit_config(V& v, Config& c) {
  v.value("run.duration", c.run.duration,
          "simulated time [s]; with run.until_steady not read: derived as run.max_duration, the most the run may last",
          Rule::positive());
  v.value("run.until_steady", c.run.until_steady,
          "double cell: end the run once its segregation analysis shows the plateau (segregated and not still "
          "changing, or resolved as not segregated), checked from run.min_duration on at every 10 % of the time so "
          "far, else at run.max_duration; the steady interval is then the second half of the run made",
          Rule::any());
  v.value("run.min_duration", c.run.min_duration,
          "with run.until_steady: simulated time of the first check [s] (required)", Rule::positive());
  v.value("run.max_duration", c.run.max_duration,
          "with run.until_steady: the most simulated time the run may last [s] (required, >= run.min_duration)",
          Rule::positive());
  v.value("run.seed", c.run.seed, "seed of the random initial state", Rule::non_negative());
  v.value("run.dt_fraction", c.run.dt_fraction, "time step as a fraction of the pair contact duration t_c",
          Rule::range(0.0, 0.2, true, false));
  v.value("run.dt", c.run.dt, "time step [s]; overrides run.dt_fraction when given; at most t_c/5",
          Rule::positive());
  v.value("run.output_interval", c.run.output_interval, "simulated time between timeseries.csv rows [s]",
          Rule::positive());
  v.value("run.progress_interval", c.run.progress_interval,
          "wall-clock seconds between progress lines on stderr (0: none)", Rule::non_negative());
  v.value("run.threads", c.run.threads,
          "OpenMP threads for one run; the results are bitwise the same for any count", Rule::range(1, 256));
  v.value("run.snapshot_interval", c.run.snapshot_interval,
          "simulated time between VTK snapshots in DIR/snapshots [s] (0: none)", Rule::non_negative());
  v.value("run.checkpoint_interval", c.run.checkpoint_interval,
          "simulated time between checkpoints (DIR/checkpoint.bin, for granseg run --resume) [s]; one is also "
          "written at the end and on SIGINT/SIGTERM (0: only those)",
          Rule::non_negative());
  v.value("run.max_overlap_fraction", c.run.max_overlap_fraction,
          "guard: stop the run when any contact overlap exceeds this fraction of R", Rule::range(0.0, 1.0, true));

  v.value("particles.count", c.particles.count, "number of particles N", Rule::range(1, 1e8));
  v.value("particles.radius", c.particles.radius, "particle radius R [m]", Rule::positive());
  v.value("particles.density", c.particles.density, "material density rho [kg/m^3]", Rule::positive());
  v.value("particles.initial_speed", c.particles.initial_speed,
          "speed of every particle in the random initial state, random directions [m/s]", Rule::non_negative());
  v.value("particles.initial_state", c.particles.initial_state,
          "CSV with columns x,y,z,vx,vy,vz,wx,wy,wz (e.g. a final_state.csv), a relative path from the working "
          "directory (the resolved config holds it absolute); empty: random placement",
          Rule::any());

  visit_contact(v, "contact.particle", c.contact.particle, "particle-particle");
  visit_contact(v, "contact.wall", c.contact.wall, "particle-wall");
  v.value("contact.lever_arm", c.contact.lever_arm,
          "lever arm of the friction torque: radius = R (paper Eq. 2, LAMMPS, LIGGGHTS); contact_point = the "
          "middle of the overlap (pairs) or the wall surface, which conserves angular momentum exactly",
          Rule::one_of({"radius", "contact_point"}));

  v.value("cell.kind", c.cell.kind,
          "single: one box with virtual windows; double: two compartments side by side in y sharing a divider "
          "with a window",
          Rule::one_of({"single", "double"}));
  v.value("cell.length", c.cell.length, "length L along the vibration axis x, cool end at x = 0 [m]",
          Rule::positive());
  v.value("cell.width", c.cell.width, "width W along y [m] (of each compartment in the double cell)",
          Rule::positive());
  v.value("cell.height", c.cell.height, "height H along z [m]", Rule::positive());
  v.value("cell.divider_thickness", c.cell.divider_thickness,
          "double cell: thickness of the divider between the compartments [m]; the window is a tunnel through "
          "it and the cell is 2W + thickness wide; 0 (the brief): a plate of zero thickness",
          Rule::non_negative());

  v.value("window.center", c.window.center, "double cell: x_l, the window centre's distance from the left piston [m]",
          Rule::non_negative());
  v.value("window.width", c.window.width, "double cell: window extent in x [m]", Rule::positive());
  v.value("window.bottom", c.window.bottom, "double cell: z of the window's lower edge [m]", Rule::non_negative());
  v.value("window.height", c.window.height, "double cell: window extent in z [m]; default up to the top of the cell (the full height)",
          Rule::positive());
  for (auto [name, piston, rule] : {std::tuple{"left_1", &c.pistons.left_1, "static"},
                                    std::tuple{"left_2", &c.pistons.left_2, "static"},
                                    std::tuple{"right_1", &c.pistons.right_1, "drive.*"},
                                    std::tuple{"right_2", &c.pistons.right_2, "drive.*"}}) {
    const std::string key = std::string("pistons.") + name;
    const std::string dflt = std::string("; default ") + rule;
    v.value(key + ".amplitude", piston->amplitude, "double cell: amplitude of piston " + key.substr(8) + " [m]" + dflt,
            Rule::non_negative());
    v.value(key + ".frequency", piston->frequency, "double cell: frequency of piston " + key.substr(8) + " [Hz]" + dflt,
            Rule::non_negative());
    v.value(key + ".phase", piston->phase, "double cell: phase of piston " + key.substr(8) + " [rad]" + dflt,
            Rule::any());
  }

  v.value("drive.amplitude", c.drive.amplitude, "piston amplitude A: x_p = L + A sin(2 pi f t + phase) [m]",
          Rule::non_negative());
  v.value("drive.frequency", c.drive.frequency, "piston frequency f [Hz]", Rule::non_negative());
  v.value("drive.phase", c.drive.phase, "piston phase [rad]", Rule::any());

  v.value("gravity.vector", c.gravity.vector, "gravitational acceleration (x, y, z) [m/s^2]; x points at the piston",
          Rule::any());

  v.value("neighbor.skin", c.neighbor.skin, "Verlet list skin [m]; lists are rebuilt after a move of skin/2",
          Rule::positive());

  v.value("measure.steady_start", c.measure.steady_start,
          "start of the steady-state interval for profile and window rates [s]; default duration/2; not with "
          "run.until_steady (there: the second half of the run made)",
          Rule::non_negative());
  v.value("measure.sample_interval", c.measure.sample_interval, "time between density-profile samples [s]",
          Rule::positive());
  v.value("measure.blocks", c.measure.blocks, "blocks of the steady interval for standard errors", Rule::range(2, 1e6));
  v.value("measure.profile_slabs", c.measure.profile_slabs, "slabs of [0, L] in the density profile",
          Rule::range(1, 1e6));
  v.value("measure.containment_check_steps", c.measure.containment_check_steps,
          "steps between checks that every particle is inside the cell (1: every step)", Rule::range(1, 1e12));

  v.table_array("virtual_windows", c.virtual_windows,
                "virtual windows on the side wall y = 0 (single cell), by default each spanning the full height",
                [](auto& w, VirtualWindowConfig& win) {
                  w.value("name", win.name, "label used in outputs", Rule::any());
                  w.value("center", win.center, "x of the window centre [m]", Rule::non_negative());
                  w.value("width", win.width, "extent of the window in x [m]", Rule::positive());
                  w.value("bottom", win.bottom, "z of the window's lower edge [m]", Rule::non_negative());
                  w.value("height", win.height, "extent of the window in z [m]; absent: up to the top of the cell",
                          Rule::positive());
                });
}

}  // namespace granseg
