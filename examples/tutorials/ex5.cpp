static char help[] = "Column collapse (paper section 5.3): grains filled into a box pack by pack, relaxed,\n\
trimmed to a column of -collapse_length x -collapse_depth x -collapse_height, then the gate face\n\
x = L_i is removed and the column collapses onto a floor that runs -collapse_runout ahead.\n\
Measurements (profile, runout, repose angle, speed history, fabric, contact network) are\n\
defined in docs/collapse.md.\n\
  -collapse_packing FILE       packing checkpoint: written if absent, reused if present (with other\n\
                               law parameters or a smaller -dt: a calibration case; nothing else)\n\
  -collapse_profile FILE.csv   free-surface profile t,x,h at -collapse_profile_times and the end\n\
  -collapse_plot PREFIX        PNG side views, profiles and the speed history (PREFIX_*.png)\n\
  -collapse_final_state FILE.csv  every grain at the end, by global id (x, v, omega, quaternion)\n\
  -collapse_wall_limit S       stop the fill at the first pack boundary after S s of wall time;\n\
                               the next run with the same -collapse_packing continues it exactly\n\
  -summary FILE                JSON: n_particles, initial_height, initial_length, final_height,\n\
                               runout_length, repose_angle, repose_fit_r2, rest_time, steps,\n\
                               wall_seconds, lost, ...\n\
Grains come from -shape_library FILE.h5 when given, else from the one shape of -shape_type.\n\
SIGTERM/SIGINT stop the phase in progress (no packing from an unfinished fill: the next run\n\
continues it from FILE.fill.json, the state at its last pack boundary), write the\n\
summary marked incomplete and exit with 128 + the signal.\n";

// The column collapse is a scene of the library (reef/collapse.hpp): this tutorial
// reads its options, runs its phases one by one, writes its data files, draws the
// pictures with scripts/plot_collapse.py and writes the -summary JSON.

#include <reef/collapse.hpp>
#include <reef/reef.hpp>

#include <cstdlib>

using namespace reef;

#ifndef REEF_SOURCE_DIR
  #define REEF_SOURCE_DIR "."
#endif

namespace {

// The pictures of -collapse_plot PREFIX, from the data files the scene wrote (PREFIX_*.csv).
PetscErrorCode Plot(MPI_Comm comm, const std::string &prefix)
{
  PetscMPIInt rank;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  if (rank == 0) {
    const std::string cmd = "/usr/bin/python3 " REEF_SOURCE_DIR "/scripts/plot_collapse.py '" + prefix + "'";
    if (std::system(cmd.c_str()) != 0) PetscCall(PetscPrintf(PETSC_COMM_SELF, "warning: the plotting script failed: %s\n", cmd.c_str()));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode Run(MPI_Comm comm)
{
  ColumnCollapse collapse(comm);
  PetscFunctionBeginUser;
  PetscCall(collapse.SetFromOptions()); // -collapse_*: the column, the fill, rest, profiles, files
  PetscCall(collapse.SetUp());          // the box, Sim (-dt, -contact_*, ...), the grains, a packing to reuse

  // The phases; each does nothing once a signal (or -collapse_wall_limit) stopped one.
  PetscCall(collapse.Fill());     // packs into the top of the box until the surface passes H_i
  PetscCall(collapse.Relax());    // -collapse_relax s of settling
  PetscCall(collapse.Trim());     // grains above H_i go; the packing is written (-collapse_packing)
  PetscCall(collapse.OpenGate()); // the face x = L_i goes; run to rest or -collapse_time
  PetscCall(collapse.Measure());  // profile, height, runout, repose angle, fabric, contacts

  if (!collapse.Stopped()) {
    PetscCall(collapse.WriteOutputs());
    if (!collapse.Options().plot.empty()) PetscCall(Plot(comm, collapse.Options().plot));
  }
  PetscCall(SummaryWrite(comm, collapse.Summary()));
  PetscFunctionReturn(0);
}

} // namespace

int main(int argc, char **argv)
{
  PetscCall(ReefInitialize(&argc, &argv, NULL, help));
  PetscCall(Run(PETSC_COMM_WORLD));
  PetscCall(ReefFinalize());
  return 0;
}
