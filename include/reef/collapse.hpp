// The column collapse (paper section 5.3, docs/collapse.md) as a scene over Sim:
// grains filled into a box pack by pack, relaxed, trimmed to a column, the gate
// face x = L_i removed, and the deposit measured once it rests.
//
//   ColumnCollapse c(comm);
//   c.SetFromOptions();   // -collapse_* options, checked
//   c.SetUp();            // the box, the grains, a packing to reuse or a fill to continue
//   c.Run();              // Fill, Relax, Trim, OpenGate, Measure (each may be called alone)
//   c.WriteOutputs();     // -collapse_profile, -collapse_speed, -collapse_plot PREFIX_*
//   SummaryWrite(comm, c.Summary());
//
// A phase stopped by SIGTERM/SIGINT (or a fill stopped by -collapse_wall_limit) ends
// the run there: Stopped() is true, later phases do nothing and Summary() is the
// summary of the state reached.
#pragma once

#include <reef/sim.hpp>
#include <reef/summary.hpp>

#include <array>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace reef {

// The scene's parameters: what the -collapse_* options set (their defaults here; 0
// where the default follows from others at SetFromOptions).
struct CollapseOptions {
  double   L = 0.1, D = 0.08, H = 0.2;           // column to build (m): -collapse_length, _depth, _height
  double   box_height = 0, insert_thickness = 0; // fill box height and its insertion layer (0: 1.5 H, H / 4)
  double   runout = 0;                           // floor ahead of the gate (m; 0: 5 L)
  double   relax = 1.0, t_collapse = 5.0;        // -collapse_relax, -collapse_time (s)
  double   relax_speed = 0; // -collapse_relax_speed: the relax ends once the mean speed is under it (m/s; 0: it lasts -collapse_relax)
  double   fill_speed = 0.05, fill_interval = 1.0, fill_min_interval = 0.05;
  PetscInt fill_max_packs = 1000, pack = 0;
  bool     fill_ballistic = false; // -collapse_fill_ballistic: a pack's fall through the empty box in closed form
  double   wall_limit = -1; // the fill stops at the first pack boundary past it (s of wall time; < 0 never)
  double   rest_speed = 0.005, rest_window = 0.1, rest_min_time = 0.2;
  PetscInt sample = 100; // steps between speed samples
  double   bin = 0;      // profile bin width (m; 0: half the mean equivalent diameter)
  std::vector<double> times = {0, 0.2, 0.4, 0.6, 1, 2, 5}; // profile times after the gate opens (s)
  std::string packing, profile, plot, speed;              // -collapse_packing, _profile, _plot, _speed
  std::string final_state;                                // -collapse_final_state: the grains at the end (a resolution study compares them)
  bool        contacts = true;                            // the final contact network into -output_file
};

// Free-surface measures of one profile (docs/collapse.md): height and toe, and the
// flank fit h = intercept - tan(theta) x between 0.15 and 0.85 of the height.
struct CollapseMeasures {
  double   H_f = 0, L_f = 0, theta = 0, r2 = 0, x_crest = 0, intercept = 0;
  PetscInt fit_points = 0;
};

// What a phase cost: wall and CPU time (s, CPU summed over ranks), steps, grains at its end.
struct CollapsePhaseCost {
  double   wall = 0, cpu = 0;
  PetscInt steps = 0, grains = 0;
};

// What the scene found; filled phase by phase.
struct CollapseResults {
  std::string stopped_phase;      // "" while nothing stopped it; "fill", "relax" or "collapse"
  bool        packing_reused = false, at_rest = false, has_fabric = false;
  PetscInt    fill_packs = 0, fill_grains = 0, trimmed = 0, n_initial = 0, n_particles = 0, lost = 0;
  PetscInt    contact_pairs = 0, wall_contacts = 0, steps = 0, collapse_steps = 0;
  CollapseMeasures initial, final; // at the gate's opening and at the end
  double      relax_time = 0; // simulated time the relax took (s; 0 with a reused packing)
  // Each phase's cost ("phases" in the summary); the fill's adds the runs a fill state continued.
  CollapsePhaseCost cost_setup, cost_fill, cost_relax, cost_collapse;
  double      gate_time = 0, fill_time = 0, rest_time = -1, collapse_time = 0; // rest and collapse times after the gate (s)
  double      solid_fraction = 0; // the column's grains (voids filled) over L_i x D x H_i
  double      mass_initial = 0, mass_final = 0, wall_seconds = 0, mean_diameter = 0, profile_bin = 0;
  double      fabric_initial[9] = {0}, fabric_final[9] = {0};     // fabric tensors of the major axes
  std::vector<std::array<double, 3>> dirs_initial, dirs_final;   // the major axes themselves
  std::vector<std::array<double, 3>> history;                    // t, phase (0 fill, 1 relax, 2 collapse), mean speed
  std::string profile_csv;                                       // t,x,h at the profile times and the end
  std::vector<std::pair<double, std::string>> views;             // grains CSV at those times (with -collapse_plot)
};

struct ColumnCollapseImpl;

class ColumnCollapse {
public:
  explicit ColumnCollapse(MPI_Comm comm);
  ~ColumnCollapse();
  ColumnCollapse(const ColumnCollapse &) = delete;
  ColumnCollapse &operator=(const ColumnCollapse &) = delete;

  // Parameters set in code before SetFromOptions (the options still override them).
  CollapseOptions &Options();
  // Reads and checks the -collapse_* options.
  PetscErrorCode SetFromOptions();
  // Builds the box, the Sim (from its own options) and the grains, checks the scene
  // against the grains before any long phase, and finds a packing to reuse or a fill
  // in progress to continue (FILE.fill.json of -collapse_packing FILE).
  PetscErrorCode SetUp();
  // The phases, in this order; each does nothing once the scene has stopped, and
  // Fill, Relax and Trim nothing when a packing is reused.
  PetscErrorCode Fill();     // packs until the surface passes H_i
  PetscErrorCode Relax();    // -collapse_relax s
  PetscErrorCode Trim();     // removes the grains above H_i and writes the packing
  PetscErrorCode OpenGate(); // removes the gate and runs to rest (or -collapse_time)
  PetscErrorCode Measure();  // final profile, measures, fabric, contact network
  PetscErrorCode Run();      // all of them
  // The data files: -collapse_profile, -collapse_speed and, with -collapse_plot PREFIX,
  // PREFIX_{profile,speed,fabric}.csv, PREFIX_grains_tT.csv and PREFIX_measures.json.
  PetscErrorCode WriteOutputs();
  PetscErrorCode View(PetscViewer) const;

  bool                   Stopped() const;
  const CollapseResults &Results() const;
  // The -summary JSON of the run as far as it went (keys in docs/collapse.md).
  const json &Summary() const;
  Sim        &GetSim();

private:
  std::unique_ptr<ColumnCollapseImpl> impl_;
};

// The scene's file options (-collapse_profile, -collapse_speed, -collapse_plot,
// -collapse_packing), for the run's file checks; ReefInitializePackage calls it.
PetscErrorCode ColumnCollapseRegisterFileOptions();

} // namespace reef
