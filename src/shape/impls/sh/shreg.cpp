// The spherical-harmonic kind and type, registered from their folder, and the SH
// builds of shape-library entries (-shape_library_as sh).
#include <reef/private/sheval.hpp>
#include <reef/shapelib.hpp>

namespace reef {

namespace {

// -shape_library_as sh: every group must hold SH coefficients.
PetscErrorCode CheckEntry(MPI_Comm comm, const std::string &path, const ShapeLibraryEntry &e)
{
  PetscFunctionBegin;
  PetscCheck(e.HasSH(), comm, PETSC_ERR_ARG_WRONG, "Shape library %s, group %s: -shape_library_as sh needs SH coefficients (sh_coeffs), the group has type %s without them",
             path.c_str(), e.name.c_str(), e.type.c_str());
  PetscFunctionReturn(0);
}

} // namespace

PetscErrorCode ShapeLibraryBuild_SH(MPI_Comm comm, const char prefix[], const ShapeLibraryEntry &e, std::shared_ptr<ShapeTemplate> *t)
{
  SHTemplateOptions opt;
  PetscBool         degree_set = PETSC_FALSE;
  PetscFunctionBegin;
  PetscCall(SHTemplateOptionsFromOptions(comm, prefix, &opt, &degree_set));
  SHCoeffs c;
  c.degree = e.sh_degree;
  c.a      = e.sh_coeffs;
  PetscCheck(!degree_set || opt.degree <= c.degree, comm, PETSC_ERR_ARG_OUTOFRANGE, "Group %s has SH degree %d; -shape_sh_degree %d is higher than it supports", e.name.c_str(),
             c.degree, (int)opt.degree);
  if (degree_set && opt.degree < c.degree) c = c.truncated(opt.degree);
  opt.degree = c.degree;
  opt.name   = e.name;
  std::shared_ptr<ShapeTemplate> s;
  PetscCall(SHTemplateCreate(c, e.sh_affine, e.sh_offset, opt, false, &s));
  *t = s;
  PetscFunctionReturn(0);
}

PetscErrorCode SHLibraryEntryMesh(const ShapeLibraryEntry &e, std::shared_ptr<Mesh> *mesh)
{
  PetscFunctionBegin;
  if (!e.HasSH()) PetscFunctionReturn(0);
  SHCoeffs c;
  c.degree = e.sh_degree;
  c.a      = e.sh_coeffs;
  SHGeometry        G;
  SHGeometryOptions go;
  go.bound_ntheta = 16;
  PetscCall(SHGeometryCreate(c, e.sh_affine, e.sh_offset, go, &G));
  auto m = std::make_shared<Mesh>();
  PetscCall(SHSurfaceMesh(G, 4, m.get()));
  *mesh = m;
  PetscFunctionReturn(0);
}

PetscErrorCode ShapeSHRegisterAll()
{
  PetscFunctionBegin;
  PetscCall(ShapeRegister(SHAPE_SH, ShapeCreate_SH));
  PetscCall(NarrowPhaseRegisterKernel(ShapeKind::Harmonic, IntrudeKernel<SHEval>));
  PetscCall(ShapeLibraryRegisterBuilder(SHAPE_SH, ShapeLibraryBuild_SH));
  PetscCall(ShapeLibraryRegisterBuilderCheck(SHAPE_SH, CheckEntry));
  PetscCall(FileOptionRegister("-shape_sh_file", FileRole::In));
  PetscFunctionReturn(0);
}

} // namespace reef
