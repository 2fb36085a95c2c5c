// reef-ct: CT volume -> labelled particles -> morphology, meshes, LS shape library.
//   reef-ct -input HEADER.json -scheme voids|filled -summary OUT.json
//           [-ct_library LIB.h5] [-ct_csv OUT.csv] [-ct_morph OUT_full.json] [-ct_mesh stl|ply -ct_output_dir DIR]
//           [-ct_sh_degree 10] [-ct_wiener 0] [-ct_median none|2d|3d] [-ct_threshold T | -ct_threshold_method sample|midpoint|otsu] [-ct_close_radius m] [-ct_ls_spacing 2e-4,0]
static const char help[] = "CT image pipeline: filters, binarisation, labelling, void filling, morphology, meshes, level sets.\n"
                           "  -input HEADER.json|FILE.tif|FILE.h5[:/dataset]  -scheme voids|filled  -summary OUT.json\n";

#include <reef/ctpipeline.hpp>
#include <reef/sh.hpp>

#include <reef/shapelib.hpp>
#include <reef/sys.hpp>

// Spherical-harmonic fit of the void-filled surface (-ct_sh_degree N): coefficients a_n^m of
// eq. 15 about the apparent centroid, into the particle's library entry (sh_coeffs, sh_offset).
static PetscErrorCode FitSH(PetscInt N, reef::ParticleResult &r, const reef::Mesh &surf, reef::ShapeLibraryEntry *e)
{
  PetscFunctionBeginUser;
  if (N <= 0 || surf.nv() == 0) PetscFunctionReturn(0);
  reef::SHCoeffs    c;
  reef::SHFitReport rep;
  PetscPushErrorHandler(PetscReturnErrorHandler, NULL); // a surface that is not star-shaped is reported, not fatal
  PetscErrorCode ierr = reef::SHFitPoints(surf.x, r.m.centroid, (int)N, &c, &rep);
  PetscPopErrorHandler();
  if (ierr) {
    r.extra["sh_fit"] = "failed: the surface is not star-shaped about its centroid";
    PetscFunctionReturn(0);
  }
  r.extra["sh_degree"]       = N;
  r.extra["sh_rms_residual"] = rep.rms_residual;
  r.extra["sh_max_residual"] = rep.max_residual;
  if (e) {
    e->sh_degree = (int)N;
    e->sh_coeffs = c.a;
    for (int a = 0; a < 3; ++a) e->sh_offset[a] = rep.centre[a];
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode Run()
{
  reef::PipelineOptions       opt;
  std::vector<reef::ParticleResult> res;
  reef::PipelineStats         st;
  PetscFunctionBeginUser;
  PetscInt  shdeg = 0;
  PetscBool help;
  PetscCall(reef::PipelineOptionsFromOptions(NULL, &opt));
  PetscOptionsBegin(PETSC_COMM_SELF, NULL, "Spherical-harmonic fit", "reef-ct");
  PetscCall(PetscOptionsInt("-ct_sh_degree", "Degree of the spherical-harmonic fit of each void-filled surface (0: none)", "", shdeg, &shdeg, NULL));
  PetscOptionsEnd();
  PetscCheck(shdeg >= 0 && shdeg <= 40, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-ct_sh_degree %d; valid degrees are 0 (no fit) .. 40", (int)shdeg);
  PetscCall(PetscOptionsHasHelp(NULL, &help));
  if (help) PetscFunctionReturn(0); // the options are listed; nothing to run
  PetscCheck(!opt.input.empty(), PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG,
             "reef-ct needs -input HEADER.json | FILE.tif | FILE.h5[:/dataset] (see -help)");
  reef::PipelineParticleHook hook = nullptr;
  if (shdeg > 0) hook = [shdeg](reef::ParticleResult &r, const reef::Mesh &m, reef::ShapeLibraryEntry *e) { return FitSH(shdeg, r, m, e); };
  PetscCall(reef::PipelineRun(opt, &res, &st, hook));
  PetscCall(PetscPrintf(PETSC_COMM_SELF, "reef-ct: %zu particles (%lld components, %lld specks removed), threshold %g, scheme %s\n", res.size(),
                        (long long)st.components, (long long)st.specks, st.threshold, opt.scheme.c_str()));
  for (const auto &r : res)
    PetscCall(PetscPrintf(PETSC_COMM_SELF, "  %4u  V_solid %.4e m^3  V_app %.4e m^3  porosity %.4f  d_eq %.4e m  a_yx %.3f a_zx %.3f  S %.3f  R %.3f\n", r.label,
                          r.m.solid_volume, r.m.apparent_volume, r.m.porosity, r.m.equivalent_diameter, r.m.a_yx, r.m.a_zx, r.m.sphericity, r.m.roundness));
  PetscFunctionReturn(0);
}

int main(int argc, char **argv)
{
  PetscCall(reef::ReefInitialize(&argc, &argv, NULL, help)); // checks the files and option files first
  PetscCall(Run());
  PetscCall(reef::ReefFinalize());
  return 0;
}
