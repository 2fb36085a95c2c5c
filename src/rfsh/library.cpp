// Builders of shape-library entries as SH or LS templates (-shape_library_as sh|ls).
#include <reef/ls.hpp>
#include <reef/rfsh.hpp>
#include <reef/templatecache.hpp>

namespace reef {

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
  } else if (!e.HasSH()) {
    sp.from   = "sphere";
    sp.radius = e.radius;
  } else {
    // An SH grain as a level set: the exact distance to its closed surface mesh.
    // (The mesh's resolution is part of LS_BUILD_VERSION: the template cache keys on it.)
    SHCoeffs c;
    c.degree = e.sh_degree;
    c.a      = e.sh_coeffs;
    SHGeometry        G;
    SHGeometryOptions go;
    go.bound_ntheta = 16;
    PetscCall(SHGeometryCreate(c, e.sh_affine, e.sh_offset, go, &G));
    auto m = std::make_shared<Mesh>();
    PetscCall(SHSurfaceMesh(G, 4, m.get()));
    sp.from = "mesh";
    sp.mesh = m;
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

} // namespace reef
