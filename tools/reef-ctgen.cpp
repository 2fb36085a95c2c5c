// reef-ctgen: synthetic coral-sand CT volume with exact truth.
//   reef-ctgen -output PREFIX [-ctgen_nlump 2 -ctgen_nstick 1 -ctgen_voxel 4e-5 -ctgen_seed 1 ...] [-format raw|tiff|hdf5]
// writes PREFIX.json + PREFIX.raw (uint16 grey), PREFIX_labels.json/.raw, PREFIX_truth.json
// (and PREFIX.tif or PREFIX.h5 with -format tiff|hdf5).
static const char help[] = "Synthetic coral-sand CT volumes (lump-like and stick-like particles with intraparticle voids) with exact truth.\n"
                           "  -output PREFIX  [-format raw|tiff|hdf5]  -ctgen_* options (see -help)\n";

#include <reef/ctsynth.hpp>
#include <reef/sys.hpp>

#include <chrono>

static PetscErrorCode Run()
{
  reef::SynthOptions              o;
  reef::Volume                    grey;
  reef::Grid<std::uint16_t>       labels;
  std::vector<reef::SynthParticle> truth;
  char                            out[PETSC_MAX_PATH_LEN] = "", fmt[16] = "raw";
  PetscBool                       set;
  PetscFunctionBeginUser;
  PetscCall(reef::SynthOptionsFromOptions(NULL, &o));
  PetscCall(PetscOptionsGetString(NULL, NULL, "-output", out, sizeof(out), &set));
  PetscCheck(set && out[0], PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "reef-ctgen needs -output PREFIX (files PREFIX.json, PREFIX.raw, PREFIX_truth.json ...)");
  PetscCall(PetscOptionsGetString(NULL, NULL, "-format", fmt, sizeof(fmt), NULL));
  const std::string f = fmt;
  PetscCheck(f == "raw" || f == "tiff" || f == "hdf5", PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "-format %s; valid formats are raw, tiff, hdf5", fmt);
  auto t0 = std::chrono::steady_clock::now();
  PetscCall(reef::SynthGenerate(o, &grey, &labels, &truth));
  PetscCall(reef::SynthWrite(out, grey, &labels, truth, o));
  if (f == "tiff") PetscCall(reef::VolumeWriteTIFF(std::string(out) + ".tif", grey));
  if (f == "hdf5") PetscCall(reef::VolumeWriteHDF5(std::string(out) + ".h5", "/volume", grey));
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  PetscCall(PetscPrintf(PETSC_COMM_SELF, "reef-ctgen: %lld x %lld x %lld voxels of %g m, %zu particles, %.1f s\n", (long long)grey.n[0], (long long)grey.n[1],
                        (long long)grey.n[2], grey.h, truth.size(), dt));
  for (const auto &p : truth)
    PetscCall(PetscPrintf(PETSC_COMM_SELF, "  %3u %-5s V_solid %.4e V_app %.4e porosity %.4f d_eq %.4e  (envelope a_yx %.3f a_zx %.3f S %.3f R %.3f)\n", p.label,
                          p.type.c_str(), p.solid_volume, p.apparent_volume, p.porosity, p.equivalent_diameter, p.a_yx, p.a_zx, p.sphericity, p.roundness));
  PetscFunctionReturn(0);
}

int main(int argc, char **argv)
{
  PetscCall(reef::FileOptionRegister("-output", reef::FileRole::Prefix, {".json", ".raw", "_labels.json", "_labels.raw", "_truth.json", ".tif", ".h5"}));
  PetscCall(reef::ReefInitialize(&argc, &argv, NULL, help)); // checks the files and option files first
  PetscCall(Run());
  PetscCall(reef::ReefFinalize());
  return 0;
}
