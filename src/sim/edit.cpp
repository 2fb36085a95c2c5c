// Sim: edits of a running scene that drivers make between phases (the column
// collapse trims its packing and opens its gate).
#include <reef/private/simimpl.hpp>

#include <algorithm>

namespace reef {

PetscErrorCode SimImpl::RemoveParticles(const std::function<bool(const ParticleRecord &)> &pred, PetscInt *n)
{
  std::vector<PetscInt> out;
  PetscInt              nloc, nglob;
  PetscFunctionBegin;
  PetscCheck(setup_, comm_, PETSC_ERR_ORDER, "Call SimImpl::SetUp() before removing particles");
  // Drop the ghosts first: they sit at the tail, where removal takes its fill-ins from.
  PetscCall(RestoreFields());
  PetscCall(DMSwarmSetLocalSizes(sw_, n_owned_, -1));
  n_ghost_ = 0;
  PetscCall(GetFields());
  for (PetscInt i = 0; i < n_owned_; ++i) {
    ParticleRecord p;
    p.gid = fl_.gid[i], p.shape = fl_.shape[i], p.flags = fl_.flags[i];
    for (int k = 0; k < 3; ++k) p.x[k] = fl_.x[3 * i + k], p.v[k] = fl_.v[3 * i + k], p.w[k] = fl_.w[3 * i + k];
    for (int k = 0; k < 4; ++k) p.q[k] = fl_.q[4 * i + k];
    if (pred(p)) out.push_back(i);
  }
  PetscCall(RestoreFields());
  for (auto it = out.rbegin(); it != out.rend(); ++it) PetscCall(DMSwarmRemovePointAtIndex(sw_, *it)); // from the back: the last point fills each hole
  PetscCall(DMSwarmGetLocalSize(sw_, &n_owned_));
  nloc = (PetscInt)out.size();
  PetscCallMPI(MPI_Allreduce(&nloc, &nglob, 1, MPIU_INT, MPI_SUM, comm_));
  if (n) *n = nglob;
  // Neighbours, ghosts and forces of the state without them (springs of removed pairs expire at the rebuild).
  PetscCall(Rebuild());
  PetscCall(ComputeForces());
  PetscFunctionReturn(0);
}

PetscErrorCode SimImpl::RemoveWallPlane(const std::string &name)
{
  PetscInt found = 0;
  PetscFunctionBegin;
  for (WallPlane &p : planes_)
    if (p.name == name && p.Active(time_)) p.t_remove = time_, ++found;
  PetscCheck(found, comm_, PETSC_ERR_ARG_WRONG, "No active wall plane named \"%s\" to remove", name.c_str());
  PetscFunctionReturn(0);
}

} // namespace reef
