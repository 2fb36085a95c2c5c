// The column collapse's set-up: the box and the grains, the checks of the scene
// against the grains, and the packing to reuse or the fill in progress to continue.
#include "collapseimpl.hpp"

#include <reef/runcontrol.hpp>

#include <algorithm>
#include <cmath>

namespace reef {

ColumnCollapse::ColumnCollapse(MPI_Comm comm) : impl_(new ColumnCollapseImpl(comm)) {}
ColumnCollapse::~ColumnCollapse() = default;
CollapseOptions       &ColumnCollapse::Options() { return impl_->o; }
bool                   ColumnCollapse::Stopped() const { return impl_->ended; }
const CollapseResults &ColumnCollapse::Results() const { return impl_->r; }
const json            &ColumnCollapse::Summary() const { return impl_->summary; }
Sim                   &ColumnCollapse::GetSim() { return impl_->sim; }

// The scene in code: a box with its gate face x = L_i, an open top, side walls
// and floor that run on ahead of the gate; the domain ends where the floor does.
PetscErrorCode ColumnCollapseImpl::AddBoxAndGrains()
{
  const CollapseOptions *c = &o;
  PetscFunctionBegin;
  auto plane = [](const char *name, double px, double py, double pz, double nx, double ny, double nz) {
    WallPlane w;
    w.name = name, w.p0[0] = px, w.p0[1] = py, w.p0[2] = pz, w.n[0] = nx, w.n[1] = ny, w.n[2] = nz;
    return w;
  };
  std::vector<WallPlane> planes = {plane("xmin", 0, 0, 0, 1, 0, 0), plane("xmax", c->L, 0, 0, -1, 0, 0), plane("ymin", 0, 0, 0, 0, 1, 0), plane("ymax", 0, c->D, 0, 0, -1, 0),
                                   plane("zmin", 0, 0, 0, 0, 0, 1)};
  std::unique_ptr<Wall> box;
  PetscCall(WallCreateFromPlanes(comm, "collapse box", planes, &box));
  sim.AddWall(std::move(box));
  const double m = 0.05 * std::max(c->L, c->H), lo[3] = {-m, -m, -m}, hi[3] = {c->L + c->runout, c->D + m, c->box_height + m};
  sim.SetDomain(lo, hi);
  sim.SetRemoveOutside(true); // grains that run off the floor's end are lost, and counted
  sim.SetDefaultTimeStep(1e-5);
  sim.SetRecordContacts(true);
  PetscCall(sim.SetFromOptions());
  PetscCall(sim.AddShapesFromOptions(NULL));
  const ShapeLibrary &lib = sim.Shapes();
  sc.rmax                 = lib.MaxBoundingRadius();
  double wsum             = 0;
  for (PetscInt i = 0; i < lib.Size(); ++i) sc.dmean += lib.Weight(i) * lib[i].equivalent_diameter, wsum += lib.Weight(i);
  sc.dmean /= wsum;
  sc.bin = c->bin > 0 ? c->bin : 0.5 * sc.dmean;
  for (PetscInt i = 0; i < lib.Size(); ++i) {
    const Eigen::Vector3d &I = lib[i].inertia;
    PetscInt               a = 0;
    for (int k = 1; k < 3; ++k)
      if (I[k] < I[a]) a = k;
    const bool distinct = !ShapeKindIsotropic(lib[i].kind) && (I.maxCoeff() - I.minCoeff()) > 1e-6 * I.maxCoeff();
    sc.major.push_back(distinct ? (double)a : -1.0);
  }
  PetscFunctionReturn(0);
}

// Checks before any long phase.
PetscErrorCode ColumnCollapseImpl::CheckGrains() const
{
  const CollapseOptions *c = &o;
  PetscFunctionBegin;
  PetscCheck(2 * sc.rmax < std::min(c->L, c->D), comm, PETSC_ERR_ARG_OUTOFRANGE,
             "The box is too small for one grain: -collapse_length %g m and -collapse_depth %g m must both exceed the largest grain's bounding diameter %g m", c->L, c->D, 2 * sc.rmax);
  PetscCheck(c->H > 2 * sc.rmax, comm, PETSC_ERR_ARG_OUTOFRANGE, "-collapse_height %g m is less than one grain (bounding diameter %g m)", c->H, 2 * sc.rmax);
  PetscCheck(c->H + 2 * sc.rmax <= c->box_height - c->insert_thickness, comm, PETSC_ERR_ARG_OUTOFRANGE,
             "The fill cannot reach -collapse_height %g m: grains are inserted in the top %g m (-collapse_insert_thickness) of a box %g m high (-collapse_box_height), so the column must "
             "stay below %g m, a grain diameter (%g m) under that layer. Raise -collapse_box_height or lower -collapse_height",
             c->H, c->insert_thickness, c->box_height, c->box_height - c->insert_thickness - 2 * sc.rmax, 2 * sc.rmax);
  PetscCheck(c->insert_thickness > 2 * sc.rmax, comm, PETSC_ERR_ARG_OUTOFRANGE, "-collapse_insert_thickness %g m is thinner than one grain (bounding diameter %g m)", c->insert_thickness,
             2 * sc.rmax);
  PetscCheck(c->runout > 2 * sc.rmax, comm, PETSC_ERR_ARG_OUTOFRANGE, "-collapse_runout %g m is shorter than one grain (bounding diameter %g m)", c->runout, 2 * sc.rmax);
  PetscFunctionReturn(0);
}

// A packing of this scene to reuse: its own scene check (PackingCheckScene) lets
// through what a calibration case may change, and so does the checkpoint's.
PetscErrorCode ColumnCollapseImpl::FindPacking()
{
  PetscBool there = PETSC_FALSE;
  PetscFunctionBegin;
  if (o.packing.empty()) PetscFunctionReturn(0);
  PetscCall(PetscTestFile(o.packing.c_str(), 'r', &there));
  reuse = there;
  if (!reuse) PetscFunctionReturn(0);
  // dt is final only at SetUp (a default fraction of the critical step); the given one is compared here.
  PetscCall(PackingSceneOf(sim, o, &ps));
  PetscCall(PackingCheckScene(comm, o.packing, ps, &t_packing, &dt_packing));
  sim.SetRestartFile(o.packing);
  // The checkpoint's own scene check then passes exactly the calibration changes: the
  // law's parameters (its type was checked above) and a smaller dt. Shapes, particles,
  // material, walls, gravity, domain and integrator must still match the packing
  // (-restart_allow adds to this on purpose).
  PetscCall(sim.AllowRestartChanges("law"));
  if (ps.dt < dt_packing) PetscCall(sim.AllowRestartChanges("dt"));
  PetscFunctionReturn(0);
}

// A fill in progress: at every pack boundary the state goes to FILE.fill-N.h5 and
// FILE.fill.json names it (written last, so it names only a complete checkpoint). A
// run that finds it continues the fill there, with the generator's own random
// numbers, so the packing is the one an uninterrupted fill makes.
PetscErrorCode ColumnCollapseImpl::ReadFillState()
{
  PetscBool there = PETSC_FALSE, ck_there = PETSC_FALSE;
  PetscFunctionBegin;
  fill_json = o.packing.empty() ? "" : o.packing + ".fill.json";
  if (reuse || fill_json.empty()) PetscFunctionReturn(0);
  PetscCall(PetscTestFile(fill_json.c_str(), 'r', &there));
  resume = there;
  if (!resume) PetscFunctionReturn(0);
  PetscCall(ReadJsonFile(comm, fill_json, &fill_state));
  PetscCheck(fill_state.contains("checkpoint") && fill_state.contains("packs") && fill_state.contains("generator"), comm, PETSC_ERR_FILE_UNEXPECTED,
             "%s lacks checkpoint, packs or generator: delete it to fill anew", fill_json.c_str());
  PetscCheck(fill_state["checkpoint"].is_string(), comm, PETSC_ERR_FILE_UNEXPECTED, "%s: \"checkpoint\" is not a file name: delete it to fill anew", fill_json.c_str());
  const std::string ck = BesideFile(fill_json, fill_state["checkpoint"].get<std::string>());
  PetscCall(PetscTestFile(ck.c_str(), 'r', &ck_there));
  PetscCheck(ck_there, comm, PETSC_ERR_FILE_OPEN,
             "%s continues the fill from the state %s, which is not there (moved or deleted?): put it back beside %s, or delete %s to fill anew", fill_json.c_str(), ck.c_str(),
             fill_json.c_str(), fill_json.c_str());
  PetscCall(PackingSceneOf(sim, o, &ps));
  PetscCall(PackingCheckScene(comm, ck.c_str(), ps, &t_packing, &dt_packing)); // the same column, law type and dt
  sim.SetRestartFile(ck);
  PetscFunctionReturn(0);
}

PetscErrorCode ColumnCollapse::SetUp()
{
  ColumnCollapseImpl &s = *impl_;
  PetscFunctionBegin;
  if (s.set_up) PetscFunctionReturn(0);
  ColumnCollapseImpl::PhaseMark m;
  PetscCall(s.Mark(&m));
  PetscCallMPI(MPI_Comm_rank(s.comm, &s.rank));
  PetscCallMPI(MPI_Comm_size(s.comm, &s.size));
  PetscCall(s.AddBoxAndGrains());
  PetscCall(s.CheckGrains());
  PetscCall(s.FindPacking());
  PetscCall(s.ReadFillState());
  s.packing_ready = s.reuse;
  s.r.packing_reused = s.reuse;
  s.r.mean_diameter  = s.sc.dmean;
  s.r.profile_bin    = s.sc.bin;
  // SIGTERM/SIGINT end a Run() after its step (Sim::Run), and between two runs the
  // phase that comes next: no packing is written from an unfinished fill or relax,
  // the summary is marked incomplete, and ReefFinalize exits with 128 + the signal.
  PetscCall(CatchInterruptSignals());
  s.sim.SetFinalTime(s.t_packing); // each phase sets its own end
  PetscCall(s.sim.SetUp());
  PetscCall(s.AddCost(m, &s.r.cost_setup));
  s.r.cost_setup.steps = 0; // a restart's step index is not set-up work
  s.set_up = true;
  PetscFunctionReturn(0);
}

PetscErrorCode ColumnCollapse::Run()
{
  PetscFunctionBegin;
  PetscCall(SetUp());
  PetscCall(Fill());
  PetscCall(Relax());
  PetscCall(Trim());
  PetscCall(OpenGate());
  PetscCall(Measure());
  PetscFunctionReturn(0);
}

PetscErrorCode ColumnCollapse::View(PetscViewer v) const
{
  const CollapseOptions &c = impl_->o;
  const CollapseResults &r = impl_->r;
  PetscFunctionBegin;
  PetscCall(PetscViewerASCIIPrintf(v, "Column collapse: column %g x %g x %g m, box height %g m, floor %g m ahead of the gate\n", c.L, c.D, c.H, c.box_height, c.runout));
  PetscCall(PetscViewerASCIIPrintf(v, "  packing %s%s\n", c.packing.empty() ? "(none)" : c.packing.c_str(), impl_->reuse ? " (reused)" : ""));
  if (!r.stopped_phase.empty()) PetscCall(PetscViewerASCIIPrintf(v, "  stopped in the %s\n", r.stopped_phase.c_str()));
  if (impl_->measured)
    PetscCall(PetscViewerASCIIPrintf(v, "  H_i %.4f m, H_f %.4f m, L_f %.4f m, repose angle %.2f deg (R^2 %.3f), rest at %.3f s\n", r.initial.H_f, r.final.H_f, r.final.L_f, r.final.theta,
                                     r.final.r2, r.rest_time));
  PetscFunctionReturn(0);
}

} // namespace reef
