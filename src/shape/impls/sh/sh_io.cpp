// SH coefficient files: CSV and groups of the HDF5 shape library.
#include "shimpl.hpp"

#include <hdf5.h>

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

namespace {
herr_t WriteDoubles(hid_t g, const char *name, const double *v, hsize_t n0, hsize_t n1 = 0)
{
  hsize_t dims[2] = {n0, n1};
  hid_t   sp = H5Screate_simple(n1 ? 2 : 1, dims, nullptr);
  if (H5Lexists(g, name, H5P_DEFAULT) > 0) H5Ldelete(g, name, H5P_DEFAULT);
  hid_t  d = H5Dcreate2(g, name, H5T_NATIVE_DOUBLE, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  herr_t e = d < 0 ? -1 : H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v);
  if (d >= 0) H5Dclose(d);
  H5Sclose(sp);
  return e;
}
herr_t WriteString(hid_t g, const char *name, const std::string &s)
{
  hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, s.size() + 1);
  hid_t sp = H5Screate(H5S_SCALAR);
  if (H5Aexists(g, name) > 0) H5Adelete(g, name);
  hid_t  a = H5Acreate2(g, name, t, sp, H5P_DEFAULT, H5P_DEFAULT);
  herr_t e = a < 0 ? -1 : H5Awrite(a, t, s.c_str());
  if (a >= 0) H5Aclose(a);
  H5Sclose(sp), H5Tclose(t);
  return e;
}
herr_t ReadDoubles(hid_t g, const char *name, std::vector<double> *v)
{
  hid_t d = H5Dopen2(g, name, H5P_DEFAULT);
  if (d < 0) return -1;
  hid_t   sp = H5Dget_space(d);
  hssize_t n = H5Sget_simple_extent_npoints(sp);
  v->resize((size_t)n);
  herr_t e = H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v->data());
  H5Sclose(sp), H5Dclose(d);
  return e;
}
} // namespace

PetscErrorCode SHWriteHDF5(const std::string &path, const ShapeTemplate &t, bool append)
{
  PetscFunctionBegin;
  PetscCheck(t.kind == ShapeKind::Harmonic && t.geometry, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "Template %s is not a spherical-harmonic shape", t.name.c_str());
  const SHGeometry &G = *static_cast<const SHGeometry *>(t.geometry.get());
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t f = -1;
  if (append) f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  if (f < 0) f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  PetscCheck(f >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "Cannot create HDF5 shape library %s", path.c_str());
  hid_t g = H5Lexists(f, t.name.c_str(), H5P_DEFAULT) > 0 ? H5Gopen2(f, t.name.c_str(), H5P_DEFAULT)
                                                          : H5Gcreate2(f, t.name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  PetscCheck(g >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "Cannot create group %s in %s", t.name.c_str(), path.c_str());
  herr_t e = 0;
  e |= WriteString(g, "type", SHAPE_SH);
  const double deg = G.coeffs.degree;
  e |= WriteDoubles(g, "degree", &deg, 1);
  e |= WriteDoubles(g, "coefficients", G.coeffs.a.data(), G.coeffs.a.size());
  e |= WriteDoubles(g, "affine", G.A, 3, 3);
  e |= WriteDoubles(g, "offset", G.o, 3);
  e |= WriteDoubles(g, "volume", &t.volume, 1);
  e |= WriteDoubles(g, "surface_area", &t.surface_area, 1);
  e |= WriteDoubles(g, "inertia", t.inertia.data(), 3);
  e |= WriteDoubles(g, "bounding_radius", &t.bounding_radius, 1);
  std::vector<double> nd;
  for (PetscInt i = 0; i < t.nodes.size(); ++i) nd.insert(nd.end(), {t.nodes.x[i], t.nodes.y[i], t.nodes.z[i], t.nodes.w[i]});
  if (!nd.empty()) e |= WriteDoubles(g, "nodes", nd.data(), (hsize_t)t.nodes.size(), 4);
  H5Gclose(g);
  H5Fclose(f);
  PetscCheck(e >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "Writing group %s of %s failed", t.name.c_str(), path.c_str());
  PetscFunctionReturn(0);
}

PetscErrorCode SHReadHDF5(const std::string &path, const std::string &name, SHCoeffs *c, double A[9], double o[3])
{
  PetscFunctionBegin;
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  PetscCheck(f >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "Cannot open HDF5 shape library %s", path.c_str());
  hid_t g = H5Gopen2(f, name.c_str(), H5P_DEFAULT);
  if (g < 0) {
    H5Fclose(f);
    SETERRQ(PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "Shape library %s has no group \"%s\" (set -shape_sh_name)", path.c_str(), name.c_str());
  }
  std::vector<double> a, aff, off, deg;
  herr_t              e = ReadDoubles(g, "coefficients", &a);
  e |= ReadDoubles(g, "degree", &deg);
  if (ReadDoubles(g, "affine", &aff) < 0) aff = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  if (ReadDoubles(g, "offset", &off) < 0) off = {0, 0, 0};
  H5Gclose(g), H5Fclose(f);
  PetscCheck(e >= 0 && !deg.empty(), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "Group %s of %s lacks SH coefficients or degree", name.c_str(), path.c_str());
  c->degree = (int)deg[0];
  PetscCheck((int)a.size() == SHCount(c->degree) && aff.size() == 9 && off.size() == 3, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED,
             "Group %s of %s: %zu coefficients for degree %d (need %d)", name.c_str(), path.c_str(), a.size(), c->degree, SHCount(c->degree));
  c->a = a;
  std::copy(aff.begin(), aff.end(), A), std::copy(off.begin(), off.end(), o);
  PetscFunctionReturn(0);
}

} // namespace reef
