// SH coefficient files: CSV, and groups of the HDF5 shape library (through reef/shapelib.hpp).
#include "shimpl.hpp"

#include <reef/shapelib.hpp>

#include <cstdio>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace reef {

PetscErrorCode SHWriteCSV(const std::string &path, const SHGeometry &G, const std::string &name)
{
  PetscFunctionBegin;
  std::ostringstream s;
  s << std::setprecision(17);
  s << "# ReefDEM spherical-harmonic shape (paper eq. 15-17), y = A (x - o), r(y/|y|) = sum a_n^m Y_n^m\n";
  s << "# name " << name << "\n# degree " << G.coeffs.degree << "\n# A";
  for (double v : G.A) s << ' ' << v;
  s << "\n# o " << G.o[0] << ' ' << G.o[1] << ' ' << G.o[2] << "\nn,m,a\n";
  for (int n = 0; n <= G.coeffs.degree; ++n)
    for (int m = -n; m <= n; ++m) s << n << ',' << m << ',' << G.coeffs.get(n, m) << '\n';
  std::ofstream out(path);
  PetscCheck(out, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "Cannot write SH coefficient file %s", path.c_str());
  out << s.str();
  PetscCheck(out.good(), PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "Writing %s failed", path.c_str());
  PetscFunctionReturn(0);
}

PetscErrorCode SHReadCSV(const std::string &path, SHCoeffs *c, double A[9], double o[3])
{
  PetscFunctionBegin;
  std::ifstream in(path);
  PetscCheck(in, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "Cannot open SH coefficient file %s", path.c_str());
  std::string line;
  int         N = -1, lineno = 0;
  for (int k = 0; k < 9; ++k) A[k] = k % 4 == 0 ? 1 : 0;
  o[0] = o[1] = o[2] = 0;
  std::vector<std::array<double, 3>> rows;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty()) continue;
    std::istringstream ls(line);
    if (line[0] == '#') {
      std::string h, key;
      ls >> h >> key;
      if (key == "degree") ls >> N;
      else if (key == "A") for (int k = 0; k < 9; ++k) ls >> A[k];
      else if (key == "o") ls >> o[0] >> o[1] >> o[2];
      continue;
    }
    if (line.rfind("n,m", 0) == 0) continue;
    std::array<double, 3> r;
    char                  c1, c2;
    ls >> r[0] >> c1 >> r[1] >> c2 >> r[2];
    PetscCheck(!ls.fail() && c1 == ',' && c2 == ',', PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s:%d: expected a row \"n,m,a\", got \"%s\"", path.c_str(), lineno,
               line.c_str());
    rows.push_back(r);
  }
  int nmax = 0;
  for (auto &r : rows) nmax = std::max(nmax, (int)r[0]);
  if (N < 0) N = nmax;
  c->degree = N;
  c->a.assign(SHCount(N), 0.0);
  for (auto &r : rows) {
    const int n = (int)r[0], m = (int)r[1];
    PetscCheck(n >= 0 && n <= N && std::abs(m) <= n, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: coefficient n=%d m=%d is outside degree %d (need |m| <= n <= %d)",
               path.c_str(), n, m, N, N);
    c->a[SHIndex(n, m)] = r[2];
  }
  PetscFunctionReturn(0);
}

PetscErrorCode SHLibraryEntry(const ShapeTemplate &t, ShapeLibraryEntry *e)
{
  PetscFunctionBegin;
  PetscCheck(t.kind == ShapeKind::Harmonic && t.geometry, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "Template %s is not a spherical-harmonic shape", t.name.c_str());
  const SHGeometry &G = *static_cast<const SHGeometry *>(t.geometry.get());
  e->name      = t.name;
  e->type      = SHAPE_SH;
  e->sh_degree = G.coeffs.degree;
  e->sh_coeffs = G.coeffs.a;
  std::copy(G.A, G.A + 9, e->sh_affine);
  std::copy(G.o, G.o + 3, e->sh_offset);
  e->volume = t.volume, e->apparent_volume = t.apparent_volume, e->equivalent_diameter = t.equivalent_diameter;
  e->surface_area = t.surface_area, e->bounding_radius = t.bounding_radius;
  for (int a = 0; a < 3; ++a) e->inertia[a] = t.inertia[a];
  PetscFunctionReturn(0);
}

PetscErrorCode SHWriteHDF5(const std::string &path, const ShapeTemplate &t, bool append)
{
  ShapeLibraryEntry  e;
  ShapeLibraryWriter w;
  PetscFunctionBegin;
  PetscCall(SHLibraryEntry(t, &e));
  e.provenance = "shfit";
  e.source     = t.name;
  PetscCall(w.Open(path, {}, append));
  PetscCall(w.Add(e));
  PetscCall(w.Close());
  PetscFunctionReturn(0);
}

PetscErrorCode SHReadHDF5(const std::string &path, const std::string &name, SHCoeffs *c, double A[9], double o[3])
{
  ShapeLibraryEntry e;
  PetscFunctionBegin;
  PetscCall(ShapeLibraryReadEntry(path, name, false, &e));
  PetscCheck(e.HasSH(), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "Shape library %s, group %s holds no SH coefficients (type %s); set -shape_sh_name to an SH group",
             path.c_str(), name.c_str(), e.type.c_str());
  c->degree = e.sh_degree;
  c->a      = e.sh_coeffs;
  std::copy(e.sh_affine, e.sh_affine + 9, A), std::copy(e.sh_offset, e.sh_offset + 3, o);
  PetscFunctionReturn(0);
}

} // namespace reef
