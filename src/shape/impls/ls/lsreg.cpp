// The level-set kind and type, registered from their folder, and the LS builds of
// shape-library entries (-shape_library_as ls): a grid as it is, the mesh of an
// entry of another representation (LSRegisterLibraryMesh), or a sphere.
#include <reef/private/lseval.hpp>
#include <reef/shapelib.hpp>

#include <utility>
#include <vector>

namespace reef {

namespace {

std::vector<std::pair<std::string, LSLibraryMeshFn>> &Meshers()
{
  static std::vector<std::pair<std::string, LSLibraryMeshFn>> m;
  return m;
}

// -shape_library_as ls: every group must hold something an LS can be made of.
PetscErrorCode CheckEntry(MPI_Comm comm, const std::string &path, const ShapeLibraryEntry &e)
{
  PetscFunctionBegin;
  PetscCheck(e.HasLS() || e.HasSH() || e.radius > 0, comm, PETSC_ERR_ARG_WRONG,
             "Shape library %s, group %s: -shape_library_as ls needs a level-set grid, SH coefficients or a sphere radius", path.c_str(), e.name.c_str());
  PetscFunctionReturn(0);
}

} // namespace

PetscErrorCode LSRegisterLibraryMesh(const char rep[], LSLibraryMeshFn fn)
{
  PetscFunctionBegin;
  for (auto &m : Meshers())
    if (m.first == rep) {
      m.second = fn;
      PetscFunctionReturn(0);
    }
  PetscCallCXX(Meshers().emplace_back(rep, fn));
  PetscFunctionReturn(0);
}

PetscErrorCode ShapeLibraryLSSpec(MPI_Comm comm, const char prefix[], const ShapeLibraryEntry &e, LSBuildSpec *out)
{
  LSBuildSpec sp;
  PetscFunctionBegin;
  PetscCall(LSBuildSpecFromOptions(comm, prefix, &sp));
  sp.name = e.name;
  if (e.HasLS()) {
    auto g = std::make_shared<LSGrid<double>>();
    for (int a = 0; a < 3; ++a) g->n[a] = (int)e.ls.dims[a], g->origin[a] = e.ls.origin[a];
    g->h = e.ls.spacing, g->inv_h = 1 / e.ls.spacing;
    g->v.assign(e.ls.phi.begin(), e.ls.phi.end());
    sp.from = "grid";
    sp.grid = g;
  } else {
    // An entry of another representation as a level set: the exact distance to the closed
    // surface mesh its representation makes (an SH grain; the mesh's resolution is part
    // of LS_BUILD_VERSION: the template cache keys on it), else a sphere.
    std::shared_ptr<Mesh> m;
    for (auto &ms : Meshers())
      if (!m) PetscCall(ms.second(e, &m));
    PetscCheck(m || !e.HasSH(), comm, PETSC_ERR_SUP, "Group %s holds SH coefficients only; building it as a level set needs the SH module in this build", e.name.c_str());
    if (m) {
      sp.from = "mesh";
      sp.mesh = m;
    } else {
      sp.from   = "sphere";
      sp.radius = e.radius;
    }
  }
  *out = sp;
  PetscFunctionReturn(0);
}

PetscErrorCode ShapeLibraryBuild_LS(MPI_Comm comm, const char prefix[], const ShapeLibraryEntry &e, std::shared_ptr<ShapeTemplate> *t)
{
  LSBuildSpec sp;
  PetscFunctionBegin;
  PetscCall(ShapeLibraryLSSpec(comm, prefix, e, &sp));
  std::shared_ptr<ShapeTemplate> s;
  PetscCall(LSTemplateCreate(comm, sp, &s));
  *t = s;
  PetscFunctionReturn(0);
}

PetscErrorCode ShapeLSRegisterAll()
{
  PetscFunctionBegin;
  PetscCall(ShapeRegister(SHAPE_LS, ShapeCreate_LS));
  PetscCall(NarrowPhaseRegisterKernel(ShapeKind::LevelSet, LSIntrudeKernel)); // IntrudeKernel<LSEval<double|float|int8>> by storage
  PetscCall(ShapeLibraryRegisterBuilder(SHAPE_LS, ShapeLibraryBuild_LS));
  PetscCall(ShapeLibraryRegisterBuilderCheck(SHAPE_LS, CheckEntry));
  PetscCall(FileOptionRegister("-shape_ls_file", FileRole::In));
  PetscFunctionReturn(0);
}

} // namespace reef
