static char help[] = "Fits spherical harmonics to a surface (mesh, level-set template, analytic shape) and writes the coefficients.\n\
Shape options are those of -shape_type sh (-shape_sh_from, -shape_sh_file, -shape_sh_degree, -shape_sh_shrink, ...).\n\
  -o FILE.h5           HDF5 shape library to write the template into (group -shape_sh_name)\n\
  -append              add the group to an existing library instead of replacing the file\n\
  -csv FILE.csv        coefficients as CSV (n,m,a with the affine map in the header)\n\
  -study NMAX          also fit degrees 1..NMAX and write volume and area against degree\n\
  -study_csv FILE      where the study goes (default sh_study.csv)\n\
  -summary FILE        JSON: degree, volume, area, reference values, residuals\n";

#include <reef/reef.hpp>
#include <reef/sh.hpp>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <sstream>

using namespace reef;

// The fit of the -shape_sh_* options; degree >= 0 (the degree study) replaces
// -shape_sh_degree and takes no surface nodes.
static PetscErrorCode Fit(PetscInt degree, std::unique_ptr<Shape> *shape)
{
  PetscFunctionBeginUser;
  PetscCall(ShapeCreateFromType(PETSC_COMM_WORLD, NULL, SHAPE_SH, shape));
  PetscCheck((*shape)->Type() == SHAPE_SH, PETSC_COMM_WORLD, PETSC_ERR_ARG_WRONG, "reef-shfit fits -shape_type sh only, got -shape_type %s", (*shape)->Type().c_str());
  if (degree >= 0) ShapeSHSetDegree(**shape, (int)degree), ShapeSHSetNodes(**shape, 0);
  PetscCall((*shape)->SetUp());
  PetscFunctionReturn(0);
}

static PetscErrorCode Run()
{
  char      out[PETSC_MAX_PATH_LEN] = "", csv[PETSC_MAX_PATH_LEN] = "", sum[PETSC_MAX_PATH_LEN] = "", scsv[PETSC_MAX_PATH_LEN] = "sh_study.csv";
  char      from[64] = "sphere", file[PETSC_MAX_PATH_LEN] = "";
  PetscInt  study = 0;
  PetscBool append = PETSC_FALSE;
  PetscReal scale = 1;
  PetscFunctionBeginUser;
  PetscOptionsBegin(PETSC_COMM_WORLD, NULL, "reef-shfit options", "reef-shfit");
  PetscCall(PetscOptionsString("-o", "HDF5 shape library", "reef-shfit", out, out, sizeof out, NULL));
  PetscCall(PetscOptionsBool("-append", "Add to an existing library", "reef-shfit", append, &append, NULL));
  PetscCall(PetscOptionsString("-csv", "Coefficient CSV", "reef-shfit", csv, csv, sizeof csv, NULL));
  PetscCall(PetscOptionsInt("-study", "Fit degrees 1..NMAX too", "reef-shfit", study, &study, NULL));
  PetscCall(PetscOptionsString("-study_csv", "Degree study CSV", "reef-shfit", scsv, scsv, sizeof scsv, NULL));
  PetscCall(PetscOptionsString("-summary", "JSON summary", "reef-shfit", sum, sum, sizeof sum, NULL));
  PetscOptionsEnd();
  PetscCheck(study >= 0 && study <= 60, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-study must lie in [0, 60], got %" PetscInt_FMT, study);
  PetscCall(PetscOptionsGetString(NULL, NULL, "-shape_sh_from", from, sizeof from, NULL));
  PetscCall(PetscOptionsGetString(NULL, NULL, "-shape_sh_file", file, sizeof file, NULL));
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-shape_sh_scale", &scale, NULL));

  std::unique_ptr<Shape> shape;
  PetscCall(Fit(-1, &shape));
  const ShapeTemplate &t = *shape->Template();
  const SHGeometry    &G = *static_cast<const SHGeometry *>(t.geometry.get());
  PetscCall(shape->View(PETSC_VIEWER_STDOUT_WORLD));
  PetscMPIInt rank;
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
  if (!rank && out[0]) PetscCall(SHWriteHDF5(out, t, append));
  if (!rank && csv[0]) PetscCall(SHWriteCSV(csv, G, t.name));

  // Reference geometry where the source has one: the mesh itself, or the analytic volume.
  double Vref = 0, Aref = 0;
  if (!std::strcmp(from, "mesh")) {
    Mesh m;
    PetscCall(TriMeshRead(file, &m));
    for (double &v : m.x) v *= scale;
    SHMassProperties mp;
    TriMeshMassProperties(m, &mp);
    Vref = mp.volume, Aref = mp.area;
  }
  nlohmann::json js;
  js["degree"] = G.coeffs.degree, js["volume"] = t.volume, js["surface_area"] = t.surface_area, js["bounding_radius"] = t.bounding_radius;
  js["a00"] = G.coeffs.a[0], js["affine"] = G.affine, js["nodes"] = t.nodes.size(), js["contact_area"] = t.contact_area;
  js["inertia"] = {t.inertia[0], t.inertia[1], t.inertia[2]};
  if (Vref > 0) js["volume_ref"] = Vref, js["area_ref"] = Aref;
  if (study > 0) {
    std::ostringstream s;
    s << "degree,volume,area,volume_ref,area_ref\n";
    for (PetscInt N = 1; N <= study; ++N) {
      std::unique_ptr<Shape> sN;
      PetscCall(Fit(N, &sN));
      char line[256];
      std::snprintf(line, sizeof line, "%d,%.10g,%.10g,%.10g,%.10g\n", (int)N, sN->Template()->volume, sN->Template()->surface_area, Vref, Aref);
      s << line;
    }
    PetscCall(WriteFileAtomic(PETSC_COMM_WORLD, scsv, s.str()));
    js["study_csv"] = scsv;
  }
  if (sum[0]) PetscCall(WriteFileAtomic(PETSC_COMM_WORLD, sum, js.dump(2) + "\n"));
  PetscFunctionReturn(0);
}

int main(int argc, char **argv)
{
  for (const char *o : {"-o", "-csv", "-study_csv"}) PetscCall(FileOptionRegister(o, FileRole::Out)); // checked with the run's other files
  PetscCall(ReefInitialize(&argc, &argv, NULL, help));
  PetscCall(Run());
  PetscCall(ReefFinalize());
  return 0;
}
