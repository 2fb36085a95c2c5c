// SimOutput: the options of what a run writes (progress, snapshots, checkpoints) and
// what it continues from (-restart, with the scene parts it may change).
#include <reef/private/simimpl.hpp>

#include <sstream>

namespace reef {

const std::vector<std::string> &SimOutput::SceneParts()
{
  static const std::vector<std::string> parts = {"shapes", "particles", "law", "material", "walls", "gravity", "domain", "dt", "integrator"};
  return parts;
}

PetscErrorCode SimOutput::AllowRestartChanges(MPI_Comm comm, const std::string &list)
{
  PetscFunctionBegin;
  std::stringstream ss(list);
  std::string       item, valid;
  for (const std::string &p : SceneParts()) valid += (valid.empty() ? "" : ", ") + p;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    bool ok = item == "all";
    for (const std::string &p : SceneParts()) ok = ok || item == p;
    PetscCheck(ok, comm, PETSC_ERR_ARG_WRONG, "-restart_allow: unknown scene part \"%s\"; valid parts are %s, all", item.c_str(), valid.c_str());
    restart_allow.insert(item);
  }
  PetscFunctionReturn(0);
}

PetscErrorCode SimOutput::SetFromOptions(MPI_Comm comm)
{
  char      buf[PETSC_MAX_PATH_LEN];
  PetscBool set;
  PetscFunctionBegin;
  PetscOptionsBegin(comm, NULL, "Output, checkpoints and restarts", "Sim");
  PetscCall(PetscOptionsBoundedInt("-monitor_interval", "Print progress every this many steps (0: never)", "Sim", monitor_interval, &monitor_interval, NULL, 0));
  PetscCall(PetscOptionsBoundedInt("-output_interval", "Write an HDF5 snapshot every this many steps (0: never)", "Sim", output_interval, &output_interval, NULL, 0));
  PetscCall(PetscStrncpy(buf, "reef_output.h5", sizeof(buf)));
  PetscCall(PetscOptionsString("-output_file", "HDF5 snapshot file (an .xmf sidecar is written beside it)", "Sim", buf, buf, sizeof(buf), NULL));
  output_file = buf;
  {
    char    *names[16];
    PetscInt nf = 16;
    PetscCall(PetscOptionsStringArray("-output_fields", "Fields written besides positions: velocity,omega,quaternion,force,torque,shape,gid (non-spherical grains: quaternion,shape always)", "Sim", names, &nf, &set));
    if (set) {
      output_fields.clear();
      for (PetscInt i = 0; i < nf; ++i) {
        output_fields.emplace_back(names[i]);
        PetscCall(PetscFree(names[i]));
      }
    }
    for (const std::string &f : output_fields)
      PetscCheck(OutputFieldWidth(f) > 0, comm, PETSC_ERR_ARG_WRONG, "-output_fields: unknown field \"%s\"; valid fields are velocity, omega, quaternion, force, torque, shape, gid", f.c_str());
  }
  PetscCall(PetscOptionsBool("-output_surfaces", "Snapshots of non-spherical grains hold every grain's surface (templates once in /shapes, each snapshot's grains in /snapshot_N/surface, shown by the .xmf)", "Sim",
                             output_surfaces, &output_surfaces, NULL));
  PetscCall(PetscOptionsRangeInt("-output_surface_cells", "Grid cells across a template's bounding sphere for its viewer surface", "Sim", surface_cells, &surface_cells, NULL, 4, 256));
  buf[0] = 0;
  PetscCall(PetscOptionsString("-checkpoint", "Checkpoint file written at the end (and every -checkpoint_interval steps)", "Sim", buf, buf, sizeof(buf), NULL));
  checkpoint_file = buf;
  PetscCall(PetscOptionsBoundedInt("-checkpoint_interval", "Checkpoint every this many steps (0: only at the end)", "Sim", checkpoint_interval, &checkpoint_interval, NULL, 0));
  buf[0] = 0;
  PetscCall(PetscOptionsString("-restart", "Continue from this checkpoint file", "Sim", buf, buf, sizeof(buf), NULL));
  restart_file = buf;
  {
    char    *names[16];
    PetscInt n = 16;
    PetscCall(PetscOptionsStringArray("-restart_allow",
                                      "Scene parts a -restart may change on purpose: shapes,particles,law,material,walls,gravity,domain,dt,integrator or all (the rest must match the checkpoint)",
                                      "Sim", names, &n, &set));
    for (PetscInt i = 0; set && i < n; ++i) {
      PetscCall(AllowRestartChanges(comm, names[i]));
      PetscCall(PetscFree(names[i]));
    }
  }
  PetscOptionsEnd();
  PetscFunctionReturn(0);
}

} // namespace reef
