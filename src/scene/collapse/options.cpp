// The column collapse's options (-collapse_*): read, completed from one another, checked.
#include "collapseimpl.hpp"

#include <cmath>

namespace reef {

namespace {

PetscErrorCode ReadString(PetscOptionItems *PetscOptionsObject, const char name[], const char text[], std::string *s)
{
  char buf[PETSC_MAX_PATH_LEN];
  PetscFunctionBegin;
  PetscCall(PetscStrncpy(buf, s->c_str(), sizeof(buf)));
  PetscCall(PetscOptionsString(name, text, "ex5", buf, buf, sizeof(buf), NULL));
  PetscCallCXX(*s = buf);
  PetscFunctionReturn(0);
}

PetscErrorCode ReadOptions(MPI_Comm comm, CollapseOptions *c)
{
  PetscBool set, contacts = c->contacts ? PETSC_TRUE : PETSC_FALSE, ballistic = c->fill_ballistic ? PETSC_TRUE : PETSC_FALSE;
  PetscFunctionBegin;
  PetscOptionsBegin(comm, NULL, "Column collapse options", "ex5");
  PetscCall(PetscOptionsReal("-collapse_length", "Column length L_i along x (m)", "ex5", c->L, &c->L, NULL));
  PetscCall(PetscOptionsReal("-collapse_depth", "Column depth along y (m)", "ex5", c->D, &c->D, NULL));
  PetscCall(PetscOptionsReal("-collapse_height", "Column height H_i after the trim (m)", "ex5", c->H, &c->H, NULL));
  PetscCall(PetscOptionsReal("-collapse_box_height", "Height of the fill box (m; 0: 1.5 H_i)", "ex5", c->box_height, &c->box_height, NULL));
  PetscCall(PetscOptionsReal("-collapse_insert_thickness", "Thickness of the insertion layer at the top of the box (m; 0: a quarter of H_i)", "ex5", c->insert_thickness, &c->insert_thickness, NULL));
  PetscCall(PetscOptionsReal("-collapse_runout", "Floor ahead of the gate (m; 0: 5 L_i)", "ex5", c->runout, &c->runout, NULL));
  PetscCall(PetscOptionsReal("-collapse_relax", "Relaxation after the fill (s; with -collapse_relax_speed, the longest)", "ex5", c->relax, &c->relax, NULL));
  PetscCall(PetscOptionsReal("-collapse_relax_speed", "The relax ends at the first sample (after -collapse_fill_min_interval) with the mean grain speed under this (m/s; 0: it lasts -collapse_relax)", "ex5",
                             c->relax_speed, &c->relax_speed, NULL));
  PetscCall(PetscOptionsReal("-collapse_time", "Longest collapse after the gate opens (s)", "ex5", c->t_collapse, &c->t_collapse, NULL));
  PetscCall(PetscOptionsReal("-collapse_rest_speed", "Mean grain speed under which the collapse is at rest (m/s)", "ex5", c->rest_speed, &c->rest_speed, NULL));
  PetscCall(PetscOptionsReal("-collapse_rest_window", "Time the mean speed must stay under -collapse_rest_speed (s)", "ex5", c->rest_window, &c->rest_window, NULL));
  PetscCall(PetscOptionsReal("-collapse_rest_min_time", "No rest is declared before this time after the gate opens (s)", "ex5", c->rest_min_time, &c->rest_min_time, NULL));
  PetscCall(PetscOptionsInt("-collapse_pack", "Grains per inserted pack (0: bounding spheres filling a quarter of the insertion layer)", "ex5", c->pack, &c->pack, NULL));
  PetscCall(PetscOptionsReal("-collapse_fill_speed", "Mean speed under which a pack has settled and the next is inserted (m/s)", "ex5", c->fill_speed, &c->fill_speed, NULL));
  PetscCall(PetscOptionsReal("-collapse_fill_interval", "Longest time between two packs (s)", "ex5", c->fill_interval, &c->fill_interval, NULL));
  PetscCall(PetscOptionsReal("-collapse_fill_min_interval", "Shortest time between two packs (s)", "ex5", c->fill_min_interval, &c->fill_min_interval, NULL));
  PetscCall(PetscOptionsBool("-collapse_fill_ballistic",
                             "Each pack's free fall through the empty box above the grains in one closed-form move, to one bounding radius above them, at the speed the fall gives",
                             "ex5", ballistic, &ballistic, NULL));
  PetscCall(PetscOptionsInt("-collapse_fill_max_packs", "Packs inserted at most before the fill is declared a failure", "ex5", c->fill_max_packs, &c->fill_max_packs, NULL));
  PetscCall(PetscOptionsReal("-collapse_wall_limit", "Stop the fill at the first pack boundary after this many seconds of wall time, to continue on the next run from FILE.fill.json (needs -collapse_packing; < 0: never)", "ex5", c->wall_limit, &c->wall_limit, NULL));
  PetscCall(PetscOptionsInt("-collapse_sample_interval", "Steps between two samples of the mean speed", "ex5", c->sample, &c->sample, NULL));
  PetscCall(PetscOptionsReal("-collapse_profile_bin", "Width of the profile bins along x (m; 0: half the mean equivalent diameter)", "ex5", c->bin, &c->bin, NULL));
  {
    double   t[32];
    PetscInt nt = 32;
    for (PetscInt k = 0; k < 32; ++k) t[k] = k < (PetscInt)c->times.size() ? c->times[k] : 0; // -help shows the defaults
    PetscCall(PetscOptionsRealArray("-collapse_profile_times", "Profile times after the gate opens (s)", "ex5", t, &nt, &set));
    if (set) PetscCallCXX(c->times.assign(t, t + nt));
  }
  PetscCall(ReadString(PetscOptionsObject, "-collapse_packing", "Packing checkpoint (written if absent, reused if present)", &c->packing));
  PetscCall(ReadString(PetscOptionsObject, "-collapse_profile", "CSV of the profile t,x,h", &c->profile));
  PetscCall(ReadString(PetscOptionsObject, "-collapse_plot", "Prefix of the PNG pictures", &c->plot));
  PetscCall(ReadString(PetscOptionsObject, "-collapse_speed", "CSV of the mean speed history t,phase,speed", &c->speed));
  PetscCall(ReadString(PetscOptionsObject, "-collapse_final_state", "CSV of every grain at the end of the collapse, by global id (gid, x, v, omega, quaternion, shape)", &c->final_state));
  PetscCall(PetscOptionsBool("-collapse_contacts", "Write the final contact network (/contacts_final) and the grains' major axes (/fabric) into the HDF5 output (-output_file)", "ex5", contacts, &contacts, NULL));
  PetscOptionsEnd();
  c->contacts       = contacts;
  c->fill_ballistic = ballistic;
  PetscFunctionReturn(0);
}

PetscErrorCode CompleteAndCheck(MPI_Comm comm, CollapseOptions *c)
{
  PetscFunctionBegin;
  auto positive = [](double v) { return v > 0 && std::isfinite(v); };
  PetscCheck(positive(c->L), comm, PETSC_ERR_ARG_OUTOFRANGE, "-collapse_length must be a positive length in m, got %g", c->L);
  PetscCheck(positive(c->D), comm, PETSC_ERR_ARG_OUTOFRANGE, "-collapse_depth must be a positive length in m, got %g", c->D);
  PetscCheck(positive(c->H), comm, PETSC_ERR_ARG_OUTOFRANGE, "-collapse_height must be a positive length in m, got %g", c->H);
  if (c->box_height == 0) c->box_height = 1.5 * c->H;
  if (c->insert_thickness == 0) c->insert_thickness = 0.25 * c->H;
  if (c->runout == 0) c->runout = 5 * c->L;
  PetscCheck(positive(c->box_height), comm, PETSC_ERR_ARG_OUTOFRANGE, "-collapse_box_height must be positive (m), got %g", c->box_height);
  PetscCheck(positive(c->insert_thickness) && c->insert_thickness < c->box_height, comm, PETSC_ERR_ARG_OUTOFRANGE,
             "-collapse_insert_thickness must be positive and below -collapse_box_height %g m, got %g", c->box_height, c->insert_thickness);
  PetscCheck(positive(c->runout), comm, PETSC_ERR_ARG_OUTOFRANGE, "-collapse_runout must be a positive length in m, got %g", c->runout);
  PetscCheck(c->relax >= 0 && std::isfinite(c->relax), comm, PETSC_ERR_ARG_OUTOFRANGE, "-collapse_relax must be >= 0 s, got %g", c->relax);
  PetscCheck(c->relax_speed >= 0 && std::isfinite(c->relax_speed), comm, PETSC_ERR_ARG_OUTOFRANGE, "-collapse_relax_speed must be a speed >= 0 m/s (0: the relax lasts -collapse_relax), got %g",
             c->relax_speed);
  PetscCheck(positive(c->t_collapse), comm, PETSC_ERR_ARG_OUTOFRANGE, "-collapse_time must be positive (s), got %g", c->t_collapse);
  PetscCheck(c->rest_speed >= 0 && std::isfinite(c->rest_speed), comm, PETSC_ERR_ARG_OUTOFRANGE, "-collapse_rest_speed must be >= 0 m/s, got %g", c->rest_speed);
  PetscCheck(c->rest_window >= 0 && std::isfinite(c->rest_window), comm, PETSC_ERR_ARG_OUTOFRANGE, "-collapse_rest_window must be >= 0 s, got %g", c->rest_window);
  PetscCheck(positive(c->fill_speed), comm, PETSC_ERR_ARG_OUTOFRANGE, "-collapse_fill_speed must be positive (m/s), got %g", c->fill_speed);
  PetscCheck(positive(c->fill_interval) && c->fill_min_interval >= 0 && c->fill_min_interval <= c->fill_interval, comm, PETSC_ERR_ARG_OUTOFRANGE,
             "-collapse_fill_interval (%g s) must be positive and at least -collapse_fill_min_interval (%g s)", c->fill_interval, c->fill_min_interval);
  PetscCheck(c->fill_max_packs > 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-collapse_fill_max_packs must be positive, got %" PetscInt_FMT, c->fill_max_packs);
  PetscCheck(c->pack >= 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-collapse_pack must be >= 0, got %" PetscInt_FMT, c->pack);
  PetscCheck(c->sample > 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-collapse_sample_interval must be positive, got %" PetscInt_FMT, c->sample);
  PetscCheck(c->bin >= 0 && std::isfinite(c->bin), comm, PETSC_ERR_ARG_OUTOFRANGE, "-collapse_profile_bin must be >= 0 m, got %g", c->bin);
  for (PetscInt k = 0; k < (PetscInt)c->times.size(); ++k)
    PetscCheck(c->times[k] >= 0 && std::isfinite(c->times[k]) && (k == 0 || c->times[k] > c->times[k - 1]), comm, PETSC_ERR_ARG_OUTOFRANGE,
               "-collapse_profile_times must be increasing times >= 0 s; entry %" PetscInt_FMT " is %g", k, c->times[k]);
  PetscFunctionReturn(0);
}

} // namespace

PetscErrorCode ColumnCollapse::SetFromOptions()
{
  PetscFunctionBegin;
  PetscCall(ReadOptions(impl_->comm, &impl_->o));
  PetscCall(CompleteAndCheck(impl_->comm, &impl_->o));
  PetscFunctionReturn(0);
}

PetscErrorCode ColumnCollapseRegisterFileOptions()
{
  PetscFunctionBegin;
  PetscCall(FileOptionRegister("-collapse_profile", FileRole::Out));
  PetscCall(FileOptionRegister("-collapse_speed", FileRole::Out));
  PetscCall(FileOptionRegister("-collapse_final_state", FileRole::Out));
  PetscCall(FileOptionRegister("-collapse_plot", FileRole::Prefix, {"_profile.csv", "_speed.csv", "_fabric.csv", "_measures.json"}));
  PetscCall(FileOptionRegister("-collapse_packing", FileRole::InOut, {".fill.json", ".part"}));
  PetscFunctionReturn(0);
}

} // namespace reef
