// reef-ct: CT volume -> labelled particles -> morphology, meshes, LS shape library.
//   reef-ct -input HEADER.json -scheme voids|filled -summary OUT.json
//           [-ct_library LIB.h5] [-ct_csv OUT.csv] [-ct_morph OUT_full.json] [-ct_mesh stl|ply -ct_output_dir DIR]
//           [-ct_wiener 0] [-ct_median none|2d|3d] [-ct_threshold T] [-ct_close_radius m] [-ct_ls_spacing 2e-4,0]
static const char help[] = "CT image pipeline: filters, binarisation, labelling, void filling, morphology, meshes, level sets.\n"
                           "  -input HEADER.json|FILE.tif|FILE.h5[:/dataset]  -scheme voids|filled  -summary OUT.json\n";

#include <reef/ctpipeline.hpp>

static PetscErrorCode Run()
{
  reef::PipelineOptions       opt;
  std::vector<reef::ParticleResult> res;
  reef::PipelineStats         st;
  PetscFunctionBeginUser;
  PetscCall(reef::PipelineOptionsFromOptions(NULL, &opt));
  PetscCheck(!opt.input.empty(), PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG,
             "reef-ct needs -input HEADER.json | FILE.tif | FILE.h5[:/dataset] (see -help)");
  PetscCall(reef::PipelineRun(opt, &res, &st));
  PetscCall(PetscPrintf(PETSC_COMM_SELF, "reef-ct: %zu particles (%lld components, %lld specks removed), threshold %g, scheme %s\n", res.size(),
                        (long long)st.components, (long long)st.specks, st.threshold, opt.scheme.c_str()));
  for (const auto &r : res)
    PetscCall(PetscPrintf(PETSC_COMM_SELF, "  %4u  V_solid %.4e m^3  V_app %.4e m^3  porosity %.4f  d_eq %.4e m  a_yx %.3f a_zx %.3f  S %.3f  R %.3f\n", r.label,
                          r.m.solid_volume, r.m.apparent_volume, r.m.porosity, r.m.equivalent_diameter, r.m.a_yx, r.m.a_zx, r.m.sphericity, r.m.roundness));
  PetscFunctionReturn(0);
}

int main(int argc, char **argv)
{
  PetscCall(PetscInitialize(&argc, &argv, NULL, help));
  PetscCall(Run());
  PetscCall(PetscFinalize());
  return 0;
}
