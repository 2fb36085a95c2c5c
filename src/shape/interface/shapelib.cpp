// Shape library files (docs/shape-library.md): the one reader and writer of the
// HDF5 layout, the builder registry and the loader behind -shape_library.
#include <reef/atomicfile.hpp>
#include <reef/shapelib.hpp>

#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <unistd.h>

namespace reef {

PetscErrorCode ShapeCheckAllocation(double bytes, const std::string &what)
{
  PetscFunctionBegin;
  const double pages = (double)sysconf(_SC_PHYS_PAGES), psize = (double)sysconf(_SC_PAGESIZE);
  const double avail = pages > 0 && psize > 0 ? pages * psize : 1e18;
  PetscCheck(std::isfinite(bytes) && bytes >= 0 && bytes <= avail, PETSC_COMM_SELF, PETSC_ERR_MEM,
             "%s needs %.3g GB, more than the %.3g GB of memory of this machine: the size is wrong or the data too large", what.c_str(), bytes / 1e9,
             avail / 1e9);
  PetscFunctionReturn(0);
}

namespace {

// ---- attribute and dataset helpers (errors are returned, never printed by HDF5)
herr_t PutAttr(hid_t g, const char *name, hid_t type, const void *v, hsize_t n)
{
  if (H5Aexists(g, name) > 0) H5Adelete(g, name);
  hid_t  s = n == 1 ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &n, nullptr);
  hid_t  a = H5Acreate2(g, name, type, s, H5P_DEFAULT, H5P_DEFAULT);
  herr_t e = a < 0 ? -1 : H5Awrite(a, type, v);
  if (a >= 0) H5Aclose(a);
  H5Sclose(s);
  return e;
}
herr_t PutD(hid_t g, const char *name, const double *v, hsize_t n = 1) { return PutAttr(g, name, H5T_NATIVE_DOUBLE, v, n); }
herr_t PutI(hid_t g, const char *name, const long long *v, hsize_t n = 1) { return PutAttr(g, name, H5T_NATIVE_LLONG, v, n); }
herr_t PutS(hid_t g, const char *name, const std::string &v)
{
  hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, v.size() + 1);
  herr_t e = PutAttr(g, name, t, v.c_str(), 1);
  H5Tclose(t);
  return e;
}
herr_t PutData(hid_t g, const char *name, hid_t filetype, hid_t memtype, const void *v, int rank, const hsize_t *dims, bool compress)
{
  if (H5Lexists(g, name, H5P_DEFAULT) > 0) H5Ldelete(g, name, H5P_DEFAULT);
  hid_t sp   = H5Screate_simple(rank, dims, nullptr);
  hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
  if (compress && H5Zfilter_avail(H5Z_FILTER_DEFLATE) > 0) {
    hsize_t ch[3];
    for (int a = 0; a < rank; ++a) ch[a] = std::min<hsize_t>(dims[a], 32);
    H5Pset_chunk(dcpl, rank, ch);
    H5Pset_deflate(dcpl, 1);
  }
  hid_t  d = H5Dcreate2(g, name, filetype, sp, H5P_DEFAULT, dcpl, H5P_DEFAULT);
  herr_t e = d < 0 ? -1 : H5Dwrite(d, memtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, v);
  if (d >= 0) H5Dclose(d);
  H5Pclose(dcpl);
  H5Sclose(sp);
  return e;
}

// Number of values of attribute `name` (0: absent).
hssize_t AttrCount(hid_t g, const char *name)
{
  if (H5Aexists(g, name) <= 0) return 0;
  hid_t    a = H5Aopen(g, name, H5P_DEFAULT);
  hid_t    s = H5Aget_space(a);
  hssize_t n = H5Sget_simple_extent_npoints(s);
  H5Sclose(s), H5Aclose(a);
  return n;
}
bool GetAttr(hid_t g, const char *name, hid_t type, void *v, hssize_t n)
{
  if (AttrCount(g, name) != n) return false;
  hid_t      a  = H5Aopen(g, name, H5P_DEFAULT);
  const bool ok = a >= 0 && H5Aread(a, type, v) >= 0;
  if (a >= 0) H5Aclose(a);
  return ok;
}
bool GetS(hid_t g, const char *name, std::string *s)
{
  if (H5Aexists(g, name) <= 0) return false;
  hid_t a = H5Aopen(g, name, H5P_DEFAULT), t = H5Aget_type(a);
  bool  ok = H5Tget_class(t) == H5T_STRING;
  if (ok) {
    if (H5Tis_variable_str(t) > 0) {
      char *buf = nullptr;
      hid_t mt  = H5Tget_native_type(t, H5T_DIR_ASCEND);
      ok        = H5Aread(a, mt, &buf) >= 0 && buf;
      if (ok) *s = buf;
      H5free_memory(buf);
      H5Tclose(mt);
    } else {
      std::vector<char> buf(H5Tget_size(t) + 1, 0);
      ok = H5Aread(a, t, buf.data()) >= 0;
      if (ok) *s = buf.data();
    }
  }
  H5Tclose(t), H5Aclose(a);
  return ok;
}
// Reads a dataset of n values (n < 0: any size) converted to the memory type; false if absent or of another size.
template <class T>
bool GetData(hid_t g, const char *name, hid_t memtype, std::vector<T> *v, hssize_t n, std::vector<hsize_t> *dims = nullptr)
{
  if (H5Lexists(g, name, H5P_DEFAULT) <= 0) return false;
  hid_t d = H5Dopen2(g, name, H5P_DEFAULT);
  if (d < 0) return false;
  hid_t          sp = H5Dget_space(d);
  const hssize_t np = H5Sget_simple_extent_npoints(sp);
  if (dims) {
    dims->resize((size_t)H5Sget_simple_extent_ndims(sp));
    H5Sget_simple_extent_dims(sp, dims->data(), nullptr);
  }
  bool ok = np >= 0 && (n < 0 || np == n);
  if (ok) {
    v->resize((size_t)np);
    ok = H5Dread(d, memtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, v->data()) >= 0;
  }
  H5Sclose(sp), H5Dclose(d);
  return ok;
}

const char *const MASS_KEYS[] = {"volume", "apparent_volume", "equivalent_diameter", "surface_area", "bounding_radius", "weight", "radius", "spacing"};

herr_t WriteGrid(hid_t g, const ShapeLibraryGrid &L)
{
  herr_t e = 0;
  e |= PutS(g, "representation", "ls");
  e |= PutD(g, "spacing", &L.spacing);
  e |= PutD(g, "origin", L.origin, 3);
  e |= PutI(g, "dims", L.dims, 3);
  const hsize_t ext[3] = {(hsize_t)L.dims[2], (hsize_t)L.dims[1], (hsize_t)L.dims[0]};
  e |= PutData(g, "phi", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, L.phi.data(), 3, ext, true);
  return e;
}

PetscErrorCode ReadGrid(hid_t g, const std::string &where, bool data, ShapeLibraryGrid *L, bool *present)
{
  PetscFunctionBegin;
  *present = H5Lexists(g, "phi", H5P_DEFAULT) > 0;
  if (!*present) PetscFunctionReturn(0);
  const bool okh = GetAttr(g, "spacing", H5T_NATIVE_DOUBLE, &L->spacing, 1), oko = GetAttr(g, "origin", H5T_NATIVE_DOUBLE, L->origin, 3);
  const bool okd = GetAttr(g, "dims", H5T_NATIVE_LLONG, L->dims, 3);
  PetscCheck(okh && oko && okd, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: a level-set grid needs the attributes spacing, origin (3) and dims (3)", where.c_str());
  PetscCheck(std::isfinite(L->spacing) && L->spacing > 0, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: level-set spacing %g is not a positive length", where.c_str(),
             L->spacing);
  for (int a = 0; a < 3; ++a) {
    PetscCheck(std::isfinite(L->origin[a]), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: level-set origin is not finite", where.c_str());
    PetscCheck(L->dims[a] > 1 && L->dims[a] < (1LL << 31), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: level-set dims %lld x %lld x %lld (each must lie in [2, 2^31))",
               where.c_str(), L->dims[0], L->dims[1], L->dims[2]);
  }
  const double n = (double)L->dims[0] * (double)L->dims[1] * (double)L->dims[2];
  PetscCall(ShapeCheckAllocation(n * sizeof(float), where + ": level-set grid"));
  if (!data) PetscFunctionReturn(0);
  std::vector<hsize_t> dims;
  PetscCheck(GetData(g, "phi", H5T_NATIVE_FLOAT, &L->phi, (hssize_t)n, &dims), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED,
             "%s: dataset phi does not hold the %lld x %lld x %lld values its dims attribute announces", where.c_str(), L->dims[0], L->dims[1], L->dims[2]);
  size_t inside = 0;
  for (size_t i = 0; i < L->phi.size(); ++i) {
    PetscCheck(std::isfinite(L->phi[i]), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: phi value %zu is %g; level-set values must be finite", where.c_str(), i,
               (double)L->phi[i]);
    inside += L->phi[i] > 0;
  }
  PetscCheck(inside > 0 && inside < L->phi.size(), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED,
             "%s: the %zu phi values are all %s: the grid holds no surface (phi > 0 inside the grain, < 0 outside)", where.c_str(), L->phi.size(),
             inside ? "positive" : "zero or negative");
  PetscFunctionReturn(0);
}

// The built-in types' data are fields of every entry (radius, sh_coeffs, the phi grid),
// read and written below; each type checks that a group of it holds its own.
PetscErrorCode CheckSphere(const ShapeLibraryEntry &e, const std::string &where)
{
  PetscFunctionBegin;
  PetscCheck(std::isfinite(e.radius) && e.radius > 0, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: type sphere needs a positive radius attribute, got %g", where.c_str(), e.radius);
  PetscFunctionReturn(0);
}
PetscErrorCode CheckSH(const ShapeLibraryEntry &e, const std::string &where)
{
  PetscFunctionBegin;
  PetscCheck(e.HasSH(), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: type sh but no sh_coeffs dataset", where.c_str());
  PetscFunctionReturn(0);
}
PetscErrorCode CheckLS(const ShapeLibraryEntry &e, const std::string &where)
{
  PetscFunctionBegin;
  PetscCheck(e.HasLS(), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: type ls but no phi dataset", where.c_str());
  PetscFunctionReturn(0);
}

// The registered types: the built-in ones first (a library is read and written by tools
// that register nothing), then those of other kinds (ShapeLibraryRegisterType).
std::vector<ShapeLibraryType> &Types()
{
  static std::vector<ShapeLibraryType> t;
  if (t.empty()) {
    const std::pair<const char *, PetscErrorCode (*)(const ShapeLibraryEntry &, const std::string &)> builtin[] = {{SHAPE_SH, CheckSH}, {SHAPE_LS, CheckLS}, {SHAPE_SPHERE, CheckSphere}};
    for (auto &b : builtin) {
      ShapeLibraryType x;
      x.name = b.first, x.check = b.second;
      t.push_back(x);
    }
  }
  return t;
}

const ShapeLibraryType *FindType(const std::string &name)
{
  for (const ShapeLibraryType &t : Types())
    if (t.name == name) return &t;
  return nullptr;
}

struct AttrScan {
  ShapeLibraryEntry *e;
};
herr_t ScanAttr(hid_t g, const char *name, const H5A_info_t *, void *op)
{
  ShapeLibraryEntry *e = static_cast<AttrScan *>(op)->e;
  for (const char *k : MASS_KEYS)
    if (!std::strcmp(k, name)) return 0;
  for (const ShapeLibraryType &t : Types())
    for (const std::string &k : t.attrs)
      if (k == name) return 0;
  double v;
  if (AttrCount(g, name) == 1) {
    hid_t a = H5Aopen(g, name, H5P_DEFAULT), t = H5Aget_type(a);
    const bool num = H5Tget_class(t) == H5T_FLOAT;
    if (num && H5Aread(a, H5T_NATIVE_DOUBLE, &v) >= 0) e->morph[name] = v;
    H5Tclose(t), H5Aclose(a);
  }
  return 0;
}

const std::vector<std::pair<std::string, ShapeLibraryBuildFn>> &Builders(const char *add = nullptr, ShapeLibraryBuildFn fn = nullptr)
{
  static std::vector<std::pair<std::string, ShapeLibraryBuildFn>> b;
  if (add) {
    for (auto &x : b)
      if (x.first == add) {
        x.second = fn;
        return b;
      }
    b.emplace_back(add, fn);
  }
  return b;
}

} // namespace

// ---- types and their groups

bool ShapeLibraryGroup::PutReal(const char name[], const double *v, size_t n) { return PutD((hid_t)id_, name, v, n) >= 0; }
bool ShapeLibraryGroup::PutString(const char name[], const std::string &v) { return PutS((hid_t)id_, name, v) >= 0; }
size_t ShapeLibraryGroup::Count(const char name[]) const { return (size_t)AttrCount((hid_t)id_, name); }
bool ShapeLibraryGroup::GetReal(const char name[], double *v, size_t n) const { return GetAttr((hid_t)id_, name, H5T_NATIVE_DOUBLE, v, (hssize_t)n); }
bool ShapeLibraryGroup::GetString(const char name[], std::string *v) const { return GetS((hid_t)id_, name, v); }

PetscErrorCode ShapeLibraryRegisterType(const ShapeLibraryType &t)
{
  PetscFunctionBegin;
  PetscCheck(!t.name.empty() && t.name != "native", PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "A shape-library type needs a name other than native");
  for (ShapeLibraryType &x : Types())
    if (x.name == t.name) {
      PetscCallCXX(x = t);
      PetscFunctionReturn(0);
    }
  PetscCallCXX(Types().push_back(t));
  PetscFunctionReturn(0);
}

std::string ShapeLibraryTypeNames()
{
  std::string s;
  for (const ShapeLibraryType &t : Types()) s += (s.empty() ? "" : ", ") + t.name;
  return s;
}

// ---- writer

ShapeLibraryWriter::~ShapeLibraryWriter()
{
  if (file_ >= 0) {
    H5Fclose((hid_t)file_);
    AtomicFileEnd(PETSC_COMM_SELF, path_, ".tmp", false);
  }
}

PetscErrorCode ShapeLibraryWriter::Open(const std::string &path, const std::map<std::string, std::string> &attrs, bool append)
{
  PetscFunctionBegin;
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  path_ = path;
  const std::string tmp = AtomicFileBegin(PETSC_COMM_SELF, path, ".tmp");
  if (append && access(path.c_str(), F_OK) == 0) {
    FILE *in = std::fopen(path.c_str(), "rb"), *out = std::fopen(tmp.c_str(), "wb");
    PetscCheck(in && out, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "Shape library %s: cannot copy it to %s to append (is the folder writable?)", path.c_str(), tmp.c_str());
    char   buf[1 << 16];
    size_t n;
    bool   ok = true;
    while ((n = std::fread(buf, 1, sizeof buf, in)) > 0) ok = ok && std::fwrite(buf, 1, n, out) == n;
    std::fclose(in);
    ok = std::fclose(out) == 0 && ok;
    PetscCheck(ok, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "Shape library %s: copying to %s failed (disk full?)", path.c_str(), tmp.c_str());
    file_ = H5Fopen(tmp.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    PetscCheck(file_ >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "Shape library %s is not an HDF5 file; cannot append to it", path.c_str());
  } else {
    file_ = H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    PetscCheck(file_ >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "Shape library %s: cannot create %s (does the folder exist, is it writable?)", path.c_str(), tmp.c_str());
  }
  herr_t          e = PutS((hid_t)file_, "format", SHAPE_LIBRARY_FORMAT);
  const long long v = SHAPE_LIBRARY_VERSION;
  e |= PutI((hid_t)file_, "version", &v);
  for (auto &kv : attrs) e |= PutS((hid_t)file_, kv.first.c_str(), kv.second);
  PetscCheck(e >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "Shape library %s: writing the file attributes failed", path.c_str());
  PetscFunctionReturn(0);
}

PetscErrorCode ShapeLibraryWriter::Add(const ShapeLibraryEntry &x)
{
  PetscFunctionBegin;
  PetscCheck(file_ >= 0, PETSC_COMM_SELF, PETSC_ERR_ORDER, "ShapeLibraryWriter::Add before Open");
  PetscCheck(!x.name.empty() && x.name.find('/') == std::string::npos && x.name != "." , PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG,
             "Shape library %s: template name \"%s\" is not a valid group name (non-empty, no '/')", path_.c_str(), x.name.c_str());
  PetscCheck(FindType(x.type), PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "Shape library %s, group %s: type \"%s\"; valid types are %s", path_.c_str(), x.name.c_str(), x.type.c_str(),
             ShapeLibraryTypeNames().c_str());
  PetscCheck(std::isfinite(x.weight) && x.weight > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Shape library %s, group %s: draw weight %g must be positive", path_.c_str(),
             x.name.c_str(), x.weight);
  const hid_t f = (hid_t)file_;
  if (H5Lexists(f, x.name.c_str(), H5P_DEFAULT) > 0) H5Ldelete(f, x.name.c_str(), H5P_DEFAULT);
  hid_t g = H5Gcreate2(f, x.name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  PetscCheck(g >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "Shape library %s: cannot create group %s", path_.c_str(), x.name.c_str());
  herr_t e = 0;
  e |= PutS(g, "type", x.type);
  e |= PutD(g, "weight", &x.weight);
  e |= PutS(g, "provenance", x.provenance);
  e |= PutS(g, "source", x.source);
  if (x.label >= 0) e |= PutI(g, "label", &x.label);
  if (x.seed >= 0) e |= PutI(g, "seed", &x.seed);
  const double *mass[] = {&x.volume, &x.apparent_volume, &x.equivalent_diameter, &x.surface_area, &x.bounding_radius};
  for (int k = 0; k < 5; ++k)
    if (*mass[k] > 0) e |= PutD(g, MASS_KEYS[k], mass[k]);
  if (x.inertia[0] > 0) e |= PutD(g, "inertia", x.inertia, 3);
  for (auto &kv : x.morph) e |= PutD(g, kv.first.c_str(), &kv.second);
  if (x.radius > 0) e |= PutD(g, "radius", &x.radius);
  if (x.HasSH()) {
    PetscCheck((int)x.sh_coeffs.size() == (x.sh_degree + 1) * (x.sh_degree + 1), PETSC_COMM_SELF, PETSC_ERR_ARG_SIZ,
               "Shape library %s, group %s: %zu SH coefficients for degree %d", path_.c_str(), x.name.c_str(), x.sh_coeffs.size(), x.sh_degree);
    const hsize_t n = x.sh_coeffs.size(), n33[2] = {3, 3}, n3 = 3;
    e |= PutData(g, "sh_coeffs", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, x.sh_coeffs.data(), 1, &n, false);
    hid_t           d   = H5Dopen2(g, "sh_coeffs", H5P_DEFAULT);
    const long long deg = x.sh_degree;
    e |= d < 0 ? -1 : PutI(d, "degree", &deg);
    if (d >= 0) H5Dclose(d);
    e |= PutData(g, "sh_affine", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, x.sh_affine, 2, n33, false);
    e |= PutData(g, "sh_offset", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, x.sh_offset, 1, &n3, false);
  }
  if (x.HasLS()) e |= WriteGrid(g, x.ls);
  for (auto &sub : x.ls_more) {
    hid_t s = H5Gcreate2(g, sub.first.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    e |= s < 0 ? -1 : WriteGrid(s, sub.second);
    if (s >= 0) H5Gclose(s);
  }
  ShapeLibraryGroup grp((long long)g, "Shape library " + path_ + ", group " + x.name);
  PetscErrorCode    ierr = 0;
  for (const ShapeLibraryType &t : Types())
    if (t.write && !ierr) ierr = t.write(grp, x); // the group stays open for the error's message
  PetscCall(ierr);
  H5Gclose(g);
  PetscCheck(e >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "Shape library %s: writing group %s failed (disk full?)", path_.c_str(), x.name.c_str());
  PetscFunctionReturn(0);
}

PetscErrorCode ShapeLibraryWriter::Close()
{
  PetscFunctionBegin;
  if (file_ < 0) PetscFunctionReturn(0);
  const herr_t e = H5Fclose((hid_t)file_);
  file_          = -1;
  PetscCall(AtomicFileEnd(PETSC_COMM_SELF, path_, ".tmp", e >= 0));
  PetscCheck(e >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "Shape library %s: closing the file failed (disk full?)", path_.c_str());
  PetscFunctionReturn(0);
}

PetscErrorCode ShapeLibraryWrite(const std::string &path, const std::vector<ShapeLibraryEntry> &entries, const std::map<std::string, std::string> &attrs)
{
  ShapeLibraryWriter w;
  PetscFunctionBegin;
  PetscCall(w.Open(path, attrs));
  for (auto &e : entries) PetscCall(w.Add(e));
  PetscCall(w.Close());
  PetscFunctionReturn(0);
}

// ---- reader

static PetscErrorCode ReadEntry(hid_t f, const std::string &path, const std::string &name, bool data, ShapeLibraryEntry *e)
{
  PetscFunctionBegin;
  const std::string where = "Shape library " + path + ", group " + name;
  hid_t             g     = H5Gopen2(f, name.c_str(), H5P_DEFAULT);
  PetscCheck(g >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "Shape library %s has no group %s", path.c_str(), name.c_str());
  *e      = ShapeLibraryEntry();
  e->name = name;
  PetscErrorCode ierr;
  auto           body = [&]() -> PetscErrorCode {
    PetscFunctionBegin;
    PetscCheck(GetS(g, "type", &e->type), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: no type attribute (%s): not a shape-library group", where.c_str(),
               ShapeLibraryTypeNames().c_str());
    const ShapeLibraryType *type = FindType(e->type);
    PetscCheck(type, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: type \"%s\"; valid types are %s", where.c_str(), e->type.c_str(), ShapeLibraryTypeNames().c_str());
    if (AttrCount(g, "weight")) {
      PetscCheck(GetAttr(g, "weight", H5T_NATIVE_DOUBLE, &e->weight, 1), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: weight is not one number", where.c_str());
      PetscCheck(std::isfinite(e->weight) && e->weight > 0, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: draw weight %g must be positive", where.c_str(), e->weight);
    }
    GetS(g, "provenance", &e->provenance);
    GetS(g, "source", &e->source);
    GetAttr(g, "label", H5T_NATIVE_LLONG, &e->label, 1);
    GetAttr(g, "seed", H5T_NATIVE_LLONG, &e->seed, 1);
    double *mass[] = {&e->volume, &e->apparent_volume, &e->equivalent_diameter, &e->surface_area, &e->bounding_radius};
    for (int k = 0; k < 5; ++k) GetAttr(g, MASS_KEYS[k], H5T_NATIVE_DOUBLE, mass[k], 1);
    GetAttr(g, "inertia", H5T_NATIVE_DOUBLE, e->inertia, 3);
    GetAttr(g, "radius", H5T_NATIVE_DOUBLE, &e->radius, 1);
    AttrScan scan{e};
    hsize_t  idx = 0;
    H5Aiterate2(g, H5_INDEX_NAME, H5_ITER_INC, &idx, ScanAttr, &scan);
    // SH
    if (H5Lexists(g, "sh_coeffs", H5P_DEFAULT) > 0) {
      hid_t     d   = H5Dopen2(g, "sh_coeffs", H5P_DEFAULT);
      long long deg = -1;
      const bool okdeg = d >= 0 && GetAttr(d, "degree", H5T_NATIVE_LLONG, &deg, 1);
      if (d >= 0) H5Dclose(d);
      PetscCheck(okdeg && deg >= 0 && deg <= 200, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: sh_coeffs has no valid degree attribute (got %lld)", where.c_str(), deg);
      e->sh_degree = (int)deg;
      const hssize_t K = (deg + 1) * (deg + 1);
      std::vector<double> a, A, o;
      PetscCheck(GetData(g, "sh_coeffs", H5T_NATIVE_DOUBLE, &a, -1), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: sh_coeffs cannot be read", where.c_str());
      PetscCheck((hssize_t)a.size() == K, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: %zu SH coefficients, but degree %lld needs (N+1)^2 = %lld", where.c_str(),
                 a.size(), deg, (long long)K);
      for (size_t k = 0; k < a.size(); ++k)
        PetscCheck(std::isfinite(a[k]), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: SH coefficient %zu is %g; coefficients must be finite", where.c_str(), k, a[k]);
      PetscCheck(a[0] > 0, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: SH coefficient a_0^0 = %g; a surface needs a positive mean radius", where.c_str(), a[0]);
      e->sh_coeffs = a;
      if (GetData(g, "sh_affine", H5T_NATIVE_DOUBLE, &A, -1)) {
        PetscCheck(A.size() == 9, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: sh_affine holds %zu values (a 3 x 3 matrix expected)", where.c_str(), A.size());
        std::copy(A.begin(), A.end(), e->sh_affine);
      }
      if (GetData(g, "sh_offset", H5T_NATIVE_DOUBLE, &o, -1)) {
        PetscCheck(o.size() == 3, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: sh_offset holds %zu values (3 expected)", where.c_str(), o.size());
        std::copy(o.begin(), o.end(), e->sh_offset);
      }
      const double *M = e->sh_affine;
      const double  det = M[0] * (M[4] * M[8] - M[5] * M[7]) - M[1] * (M[3] * M[8] - M[5] * M[6]) + M[2] * (M[3] * M[7] - M[4] * M[6]);
      PetscCheck(std::isfinite(det) && std::fabs(det) > 1e-12, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: sh_affine is singular or not finite (det %g)", where.c_str(),
                 det);
      for (int k = 0; k < 3; ++k) PetscCheck(std::isfinite(e->sh_offset[k]), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: sh_offset is not finite", where.c_str());
    }
    bool has_ls;
    PetscCall(ReadGrid(g, where, data, &e->ls, &has_ls));
    const double size = e->equivalent_diameter > 0 ? e->equivalent_diameter : 2 * e->bounding_radius;
    PetscCheck(!has_ls || !(size > 0) || e->ls.spacing < size, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED,
               "%s: level-set spacing %g m is not below the grain's size %g m (equivalent diameter): the grid cannot hold the grain; the library is damaged", where.c_str(),
               e->ls.spacing, size);
    if (!data && has_ls) e->ls.phi.assign(1, 0.0f); // marks the grid as present
    const ShapeLibraryGroup grp((long long)g, where);
    for (const ShapeLibraryType &t : Types())
      if (t.read) PetscCall(t.read(grp, e));
    if (type->check) PetscCall(type->check(*e, where)); // the native type's own parts are there
    PetscFunctionReturn(0);
  };
  ierr = body(); // on an error the group is left open: the message must reach the error handler
  PetscCall(ierr);
  H5Gclose(g);
  PetscFunctionReturn(0);
}

static herr_t ListGroup(hid_t g, const char *name, const H5L_info_t *, void *op)
{
  H5O_info_t oi;
  if (H5Oget_info_by_name2(g, name, &oi, H5O_INFO_BASIC, H5P_DEFAULT) >= 0 && oi.type == H5O_TYPE_GROUP) static_cast<std::vector<std::string> *>(op)->push_back(name);
  return 0;
}

static PetscErrorCode OpenLibrary(const std::string &path, hid_t *f)
{
  PetscFunctionBegin;
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  PetscCheck(access(path.c_str(), R_OK) == 0, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "Shape library %s does not exist or cannot be read (libraries are made by reef-ct -ct_library, reef-rfsh -o or reef-shfit -o; those the option files in share/options/collapse name, by scripts/paper-grains)", path.c_str());
  *f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  PetscCheck(*f >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "Shape library %s is not an HDF5 file (or it is damaged)", path.c_str());
  PetscFunctionReturn(0);
}

PetscErrorCode ShapeLibraryReadEntry(const std::string &path, const std::string &group, bool data, ShapeLibraryEntry *e)
{
  hid_t f;
  PetscFunctionBegin;
  PetscCall(OpenLibrary(path, &f));
  PetscCall(ReadEntry(f, path, group[0] == '/' ? group.substr(1) : group, data, e));
  H5Fclose(f);
  PetscFunctionReturn(0);
}

PetscErrorCode ShapeLibraryReadGrid(const std::string &path, const std::string &group, ShapeLibraryGrid *grid)
{
  hid_t f;
  bool  present = false;
  PetscFunctionBegin;
  PetscCall(OpenLibrary(path, &f));
  const std::string where = path + ":" + group;
  const hid_t       g     = H5Gopen2(f, group.c_str(), H5P_DEFAULT);
  if (g < 0) H5Fclose(f);
  PetscCheck(g >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "Shape library %s has no group %s", path.c_str(), group.c_str());
  const PetscErrorCode ierr = ReadGrid(g, where, true, grid, &present);
  H5Gclose(g);
  H5Fclose(f);
  PetscCall(ierr);
  PetscCheck(present, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s holds no level-set grid (no phi dataset)", where.c_str());
  PetscFunctionReturn(0);
}

PetscErrorCode ShapeLibraryRead(const std::string &path, bool data, std::vector<ShapeLibraryEntry> *entries, std::map<std::string, std::string> *attrs)
{
  hid_t f;
  PetscFunctionBegin;
  PetscCall(OpenLibrary(path, &f));
  std::vector<std::string> names;
  hsize_t                  idx = 0;
  H5Literate(f, H5_INDEX_NAME, H5_ITER_INC, &idx, ListGroup, &names);
  if (attrs) {
    attrs->clear();
    for (const char *k : {"format", "scheme", "source", "voxel_size"}) {
      std::string v;
      if (GetS(f, k, &v)) (*attrs)[k] = v;
    }
  }
  entries->clear();
  for (auto &n : names) {
    ShapeLibraryEntry e;
    PetscCall(ReadEntry(f, path, n, data, &e));
    entries->push_back(std::move(e));
  }
  H5Fclose(f);
  PetscCheck(!entries->empty(), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "Shape library %s holds no template group", path.c_str());
  PetscFunctionReturn(0);
}

// ---- builders and the loader

PetscErrorCode ShapeLibraryRegisterBuilder(const char as[], ShapeLibraryBuildFn fn)
{
  PetscFunctionBegin;
  Builders(as, fn);
  PetscFunctionReturn(0);
}

namespace {
std::vector<std::pair<std::string, ShapeLibraryCheckFn>> &BuilderChecks()
{
  static std::vector<std::pair<std::string, ShapeLibraryCheckFn>> c;
  return c;
}
} // namespace

PetscErrorCode ShapeLibraryRegisterBuilderCheck(const char as[], ShapeLibraryCheckFn fn)
{
  PetscFunctionBegin;
  for (auto &x : BuilderChecks())
    if (x.first == as) {
      x.second = fn;
      PetscFunctionReturn(0);
    }
  PetscCallCXX(BuilderChecks().emplace_back(as, fn));
  PetscFunctionReturn(0);
}

namespace {
std::vector<std::pair<std::string, ShapeLibraryBuildManyFn>> &ManyBuilders()
{
  static std::vector<std::pair<std::string, ShapeLibraryBuildManyFn>> b;
  return b;
}
} // namespace

PetscErrorCode ShapeLibraryRegisterBuilderMany(const char as[], ShapeLibraryBuildManyFn fn)
{
  PetscFunctionBegin;
  for (auto &x : ManyBuilders())
    if (x.first == as) {
      x.second = fn;
      PetscFunctionReturn(0);
    }
  PetscCallCXX(ManyBuilders().emplace_back(as, fn));
  PetscFunctionReturn(0);
}

PetscErrorCode ShapeLibraryBuildOne(MPI_Comm comm, const char prefix[], const std::string &path, const ShapeLibraryEntry &e, const std::string &rep, ShapeLibraryBuildFn fn,
                                    std::shared_ptr<ShapeTemplate> *t)
{
  std::string why;
  PetscFunctionBegin;
  // A template that cannot be built is said with its file and group (the builder knows neither).
  const PetscErrorCode ierr = CallQuietly([&]() { return fn(comm, prefix, e, t); }, &why);
  PetscCheck(!ierr, comm, ierr, "Shape library %s, group %s (built as %s): %s", path.c_str(), e.name.c_str(), rep.c_str(), why.c_str());
  PetscFunctionReturn(0);
}

PetscErrorCode ShapeLibraryLoad(MPI_Comm comm, const char prefix[], const std::string &path, const std::string &as, ShapeLibrary *lib, ShapeLibraryLoadInfo *info)
{
  std::vector<ShapeLibraryEntry> entries;
  PetscFunctionBegin;
  {
    std::string valid;
    bool        known = as == "native";
    for (auto &b : Builders()) known = known || b.first == as, valid += b.first + ", ";
    PetscCheck(known, comm, PETSC_ERR_ARG_WRONG, "-shape_library_as %s; valid values are %snative", as.c_str(), valid.c_str());
  }
  PetscCall(ShapeLibraryRead(path, true, &entries));
  ShapeLibraryLoadInfo in;
  in.as = as;
  std::vector<std::string>                    reps(entries.size());
  std::vector<std::shared_ptr<ShapeTemplate>> built(entries.size());
  for (size_t i = 0; i < entries.size(); ++i) {
    const ShapeLibraryEntry &e   = entries[i];
    const std::string       &rep = reps[i] = as == "native" ? e.type : as;
    for (auto &c : BuilderChecks()) // what the representation needs of a group, before any build
      if (c.first == rep && c.second) PetscCall(c.second(comm, path, e));
  }
  // Representations with a builder of many entries at once (a cache of built templates) get all theirs in one call.
  for (auto &mb : ManyBuilders()) {
    std::vector<const ShapeLibraryEntry *> es;
    std::vector<size_t>                    at;
    for (size_t i = 0; i < entries.size(); ++i)
      if (reps[i] == mb.first) es.push_back(&entries[i]), at.push_back(i);
    if (es.empty() || !mb.second) continue;
    std::vector<std::shared_ptr<ShapeTemplate>> ts;
    PetscCall(mb.second(comm, prefix, path, es, &ts));
    PetscCheck(ts.size() == es.size(), comm, PETSC_ERR_PLIB, "Builder of %s made %zu templates for %zu groups", mb.first.c_str(), ts.size(), es.size());
    for (size_t k = 0; k < at.size(); ++k) built[at[k]] = ts[k];
  }
  for (size_t i = 0; i < entries.size(); ++i) {
    const ShapeLibraryEntry       &e   = entries[i];
    const std::string             &rep = reps[i];
    std::shared_ptr<ShapeTemplate> t   = built[i];
    if (!t) {
      ShapeLibraryBuildFn fn = nullptr;
      for (auto &b : Builders())
        if (b.first == rep) fn = b.second;
      PetscCheck(fn, comm, PETSC_ERR_SUP, "Shape library %s, group %s: no builder for representation %s in this build", path.c_str(), e.name.c_str(), rep.c_str());
      PetscCall(ShapeLibraryBuildOne(comm, prefix, path, e, rep, fn, &t));
    }
    t->name = path + ":/" + e.name;
    in.geometry_bytes += t->geometry_bytes;
    in.node_count += (size_t)t->nodes.size();
    lib->Add(t, e.weight);
    ++in.templates;
  }
  if (info) *info = in;
  PetscFunctionReturn(0);
}

} // namespace reef
