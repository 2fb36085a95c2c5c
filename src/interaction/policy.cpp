// The pair pipeline's options and kind policy (include/reef/private/interaction.hpp):
// which templates take their kind's exact contacts, node patches, node lists.
#include <reef/private/interaction.hpp>

namespace reef {

PetscErrorCode Interactions::SetFromOptions(PetscOptionItems *PetscOptionsObject)
{
  PetscFunctionBegin;
  PetscCall(PetscOptionsBool("-contact_sphere_analytic", "Exact sphere-sphere and sphere-wall kernel (off: the SDF node path)", "Sim", opt_.analytic, &opt_.analytic, NULL));
  PetscCall(PetscOptionsBool("-contact_node_patches", "Nodes of spherical surfaces stand for patches of their sphere against walls (an LS or SH sphere rolls as a sphere; docs/contact.md)", "Sim",
                             opt_.node_patches, &opt_.node_patches, NULL));
  PetscCall(PetscOptionsBool("-narrow_coherence", "Keep each pair's possibly intruding nodes between steps (exact: the same records as a full scan)", "Sim", opt_.coherence, &opt_.coherence, NULL));
  PetscFunctionReturn(0);
}

PetscErrorCode Interactions::SetFromOptionsReach(MPI_Comm comm) { return NarrowReachFromOptions(comm, &opt_.reach); }

PetscErrorCode Interactions::SetKinds(const ShapeLibrary &lib)
{
  PetscFunctionBegin;
  kinds_lib_ = &lib;
  PetscCallCXX(exact_.assign(lib.Size(), 0));
  for (PetscInt s = 0; s < lib.Size(); ++s) {
    const ShapeKindOps &ops = NarrowPhaseKindOps(lib[s].kind);
    exact_[s]               = opt_.analytic && ops.exact_pair && ops.exact_plane;
  }
  PetscFunctionReturn(0);
}

bool Interactions::AllExact() const
{
  for (unsigned char e : exact_)
    if (!e) return false;
  return true;
}

bool Interactions::AllIsotropic() const
{
  for (PetscInt s = 0; kinds_lib_ && s < kinds_lib_->Size(); ++s)
    if (!NarrowPhaseKindOps((*kinds_lib_)[s].kind).isotropic) return false;
  return true;
}

PetscErrorCode Interactions::BuildPatches(const ShapeLibrary &lib)
{
  PetscFunctionBegin;
  patches_.clear();
  if (!opt_.node_patches) PetscFunctionReturn(0); // a pair of patches keeps its sphere's depth under either -contact_point_depth
  PetscCallCXX(patches_.resize(lib.Size()));
  for (PetscInt s = 0; s < lib.Size(); ++s)
    if (!exact_[s] && lib[s].nodes.size() > 0) {
      const NodePatches &P = patches_[s];
      PetscCall(NodePatchesBuild(lib[s], &patches_[s]));
      PetscCall(PetscInfo(NULL, "Node patches of shape %s: %" PetscInt_FMT " of %" PetscInt_FMT " nodes (the others points), margin %g m, fit rms %g m\n", lib[s].name.c_str(), P.npatch,
                          lib[s].nodes.size(), P.margin, P.rms_fit));
    }
  PetscFunctionReturn(0);
}

} // namespace reef
