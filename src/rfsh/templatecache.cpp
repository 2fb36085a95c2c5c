// The cache of built LS templates of a shape library (include/reef/templatecache.hpp).
//
// File layout (HDF5, version 1): root attributes format, version, key, ls_build_version,
// library (the path it was built from), count; one group t00000, t00001, ... per entry in
// the library's order, each with
//   head      doubles, the fixed fields below (grid header, mass properties, radii, counts)
//   phi       doubles, the final grid (x fastest)
//   nodes     doubles, x, y, z, w of the surface nodes one after the other, then xyzw unless
//             it is those interleaved (head says which; it is then made again on reading)
//   clusters  doubles, c0 c1 c2 r per culling cluster; cluster_range long longs, begin end
//   checksum  attribute: a hash of every value above, checked on reading.
#include <reef/atomicfile.hpp>
#include <reef/sys.hpp>
#include <reef/templatecache.hpp>

#include <hdf5.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <sys/stat.h>
#include <unistd.h>

namespace reef {

namespace {

// Two independent 64-bit hashes over the same bytes (FNV-1a and a multiply-rotate one): a
// 128-bit key.
struct Hash {
  uint64_t a = 1469598103934665603ULL, b = 0x9e3779b97f4a7c15ULL;
  void     Bytes(const void *p, size_t n)
  {
    const unsigned char *c = static_cast<const unsigned char *>(p);
    for (size_t i = 0; i < n; ++i) {
      a = (a ^ c[i]) * 1099511628211ULL;
      b = (b ^ c[i]) * 0xff51afd7ed558ccdULL;
      b = (b << 31) | (b >> 33);
    }
  }
  template <class T>
  void Value(const T &v)
  {
    Bytes(&v, sizeof v);
  }
  template <class T>
  void Vector(const std::vector<T> &v)
  {
    Value((uint64_t)v.size());
    if (!v.empty()) Bytes(v.data(), v.size() * sizeof(T));
  }
  void Text(const std::string &s)
  {
    Value((uint64_t)s.size());
    Bytes(s.data(), s.size());
  }
  std::string Hex() const
  {
    char s[40];
    std::snprintf(s, sizeof s, "%016llx%016llx", (unsigned long long)a, (unsigned long long)b);
    return s;
  }
};

// The fixed doubles of a template's head, in this order.
constexpr int HEAD_N = 3 + 3 + 6 + 6 + 4 + 3 + 9 + 3 + 9 + 1 + 3 + 3; // = 53

// Whether nodes.xyzw is x, y, z, w interleaved (SurfaceNodesCluster makes it so): it is then
// not stored but made again on reading.
bool Interleaved(const SurfaceNodes &n)
{
  if (n.xyzw.size() != 4 * n.x.size()) return false;
  for (size_t k = 0; k < n.x.size(); ++k)
    if (std::memcmp(&n.xyzw[4 * k], &n.x[k], 8) || std::memcmp(&n.xyzw[4 * k + 1], &n.y[k], 8) || std::memcmp(&n.xyzw[4 * k + 2], &n.z[k], 8) ||
        std::memcmp(&n.xyzw[4 * k + 3], &n.w[k], 8))
      return false;
  return true;
}

void PackHead(const LSTemplateParts &p, std::vector<double> *h)
{
  const LSGrid<double>   &g = p.grid;
  const LSMassProperties &m = p.mp;
  h->clear();
  for (int a = 0; a < 3; ++a) h->push_back(g.n[a]);
  for (int a = 0; a < 3; ++a) h->push_back(g.origin[a]);
  for (double v : {g.h, g.inv_h, g.scale, g.err, g.lip, Interleaved(p.nodes) ? 1.0 : 0.0}) h->push_back(v);
  for (int f = 0; f < 6; ++f) h->push_back(g.face_out[f]);
  for (double v : {m.volume, m.apparent_volume, m.area, m.void_area}) h->push_back(v);
  for (int a = 0; a < 3; ++a) h->push_back(m.centroid[a]);
  for (int a = 0; a < 9; ++a) h->push_back(m.inertia.data()[a]);
  for (int a = 0; a < 3; ++a) h->push_back(m.principal[a]);
  for (int a = 0; a < 9; ++a) h->push_back(m.axes.data()[a]);
  h->push_back(m.voids);
  for (double v : {p.bounding_radius, p.carried, p.nodes.rho}) h->push_back(v);
  for (double v : {(double)p.nodes.x.size(), (double)p.nodes.clusters.size(), (double)p.nodes.xyzw.size()}) h->push_back(v);
}

bool UnpackHead(const std::vector<double> &h, LSTemplateParts *p, size_t *nn, size_t *nc, size_t *nq, bool *interleaved)
{
  if (h.size() != HEAD_N) return false;
  LSGrid<double>   &g = p->grid;
  LSMassProperties &m = p->mp;
  size_t            k = 0;
  for (int a = 0; a < 3; ++a) {
    const double v = h[k++];
    if (!(v >= 2 && v < 1e5)) return false;
    g.n[a] = (int)v;
  }
  for (int a = 0; a < 3; ++a) g.origin[a] = h[k++];
  g.h = h[k++], g.inv_h = h[k++], g.scale = h[k++], g.err = h[k++], g.lip = h[k++], *interleaved = h[k++] == 1;
  for (int f = 0; f < 6; ++f) g.face_out[f] = h[k++];
  m.volume = h[k++], m.apparent_volume = h[k++], m.area = h[k++], m.void_area = h[k++];
  for (int a = 0; a < 3; ++a) m.centroid[a] = h[k++];
  for (int a = 0; a < 9; ++a) m.inertia.data()[a] = h[k++];
  for (int a = 0; a < 3; ++a) m.principal[a] = h[k++];
  for (int a = 0; a < 9; ++a) m.axes.data()[a] = h[k++];
  m.voids            = (int)h[k++];
  p->bounding_radius = h[k++], p->carried = h[k++], p->nodes.rho = h[k++];
  for (size_t *c : {nn, nc, nq}) {
    const double v = h[k++];
    if (!(v >= 0 && v < 1e9)) return false;
    *c = (size_t)v;
  }
  return (*nq == 4 * *nn || (*nq == 0 && !*interleaved)) && std::isfinite(g.h) && g.h > 0;
}

uint64_t Checksum(const std::vector<double> &head, const LSTemplateParts &p, const std::vector<long long> &range)
{
  Hash H;
  H.Vector(head);
  H.Vector(p.grid.v);
  for (auto *v : {&p.nodes.x, &p.nodes.y, &p.nodes.z, &p.nodes.w, &p.nodes.xyzw}) H.Vector(*v);
  for (auto &c : p.nodes.clusters) H.Bytes(c.c, sizeof c.c), H.Value(c.r);
  H.Vector(range);
  return H.a ^ H.b;
}

// Writes a 1-D dataset of n values of mem type t (stored as that type).
herr_t PutData(hid_t g, const char *name, hid_t t, const void *v, hsize_t n)
{
  hid_t  s = H5Screate_simple(1, &n, nullptr);
  hid_t  d = H5Dcreate2(g, name, t, s, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  herr_t e = d < 0 ? -1 : (n ? H5Dwrite(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, v) : 0);
  if (d >= 0 && H5Dclose(d) < 0) e = -1;
  H5Sclose(s);
  return e;
}

// Reads a 1-D dataset of exactly n values of mem type t; false on any mismatch or error.
bool GetData(hid_t g, const char *name, hid_t t, void *v, size_t n)
{
  if (H5Lexists(g, name, H5P_DEFAULT) <= 0) return false;
  hid_t d = H5Dopen2(g, name, H5P_DEFAULT);
  if (d < 0) return false;
  hid_t   s = H5Dget_space(d);
  hsize_t dims[1] = {0};
  bool    ok      = s >= 0 && H5Sget_simple_extent_ndims(s) == 1 && H5Sget_simple_extent_dims(s, dims, nullptr) == 1 && dims[0] == n;
  if (ok && n) ok = H5Dread(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, v) >= 0;
  if (s >= 0) H5Sclose(s);
  H5Dclose(d);
  return ok;
}

herr_t PutText(hid_t g, const char *name, const std::string &v)
{
  hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, v.size() + 1);
  hid_t  s = H5Screate(H5S_SCALAR);
  hid_t  a = H5Acreate2(g, name, t, s, H5P_DEFAULT, H5P_DEFAULT);
  herr_t e = a < 0 ? -1 : H5Awrite(a, t, v.c_str());
  if (a >= 0) H5Aclose(a);
  H5Sclose(s);
  H5Tclose(t);
  return e;
}

bool GetText(hid_t g, const char *name, std::string *v)
{
  if (H5Aexists(g, name) <= 0) return false;
  hid_t a = H5Aopen(g, name, H5P_DEFAULT);
  if (a < 0) return false;
  hid_t ft = H5Aget_type(a);
  bool  ok = ft >= 0 && H5Tget_class(ft) == H5T_STRING;
  if (ok) {
    const size_t      n = H5Tget_size(ft);
    std::vector<char> b(n + 1, 0);
    hid_t             t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, n);
    ok = H5Aread(a, t, b.data()) >= 0;
    H5Tclose(t);
    if (ok) *v = std::string(b.data());
  }
  if (ft >= 0) H5Tclose(ft);
  H5Aclose(a);
  return ok;
}

herr_t PutLong(hid_t g, const char *name, long long v)
{
  hid_t  s = H5Screate(H5S_SCALAR);
  hid_t  a = H5Acreate2(g, name, H5T_NATIVE_LLONG, s, H5P_DEFAULT, H5P_DEFAULT);
  herr_t e = a < 0 ? -1 : H5Awrite(a, H5T_NATIVE_LLONG, &v);
  if (a >= 0) H5Aclose(a);
  H5Sclose(s);
  return e;
}

bool GetLong(hid_t g, const char *name, long long *v)
{
  if (H5Aexists(g, name) <= 0) return false;
  hid_t a = H5Aopen(g, name, H5P_DEFAULT);
  if (a < 0) return false;
  const bool ok = H5Aread(a, H5T_NATIVE_LLONG, v) >= 0;
  H5Aclose(a);
  return ok;
}

bool IsDir(const std::string &p)
{
  struct stat st;
  return stat(p.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

} // namespace

std::string TemplateCacheKeyLS(const LSBuildSpec &sp, const std::vector<const ShapeLibraryEntry *> &entries)
{
  Hash H;
  H.Text(TEMPLATE_CACHE_FORMAT);
  H.Value((int)TEMPLATE_CACHE_VERSION), H.Value((int)LS_BUILD_VERSION);
  // Every option that changes what LSTemplateBuildParts makes from a library entry.
  H.Value(sp.spacing), H.Value((long long)sp.cells), H.Value(sp.build_spacing), H.Value(sp.hollow);
  H.Value((long long)sp.nodes.n), H.Value((int)sp.nodes.voids), H.Value((long long)sp.nodes.per_cluster), H.Value(sp.nodes.open_radius), H.Value(sp.nodes.seed);
  H.Value((uint64_t)entries.size());
  // Every part of an entry its build reads (ShapeLibraryLSSpec): the name, and the grid, the SH
  // surface or the radius, whichever it is built from.
  for (const ShapeLibraryEntry *e : entries) {
    H.Text(e->name);
    if (e->HasLS()) {
      H.Text("grid");
      H.Bytes(e->ls.dims, sizeof e->ls.dims), H.Value(e->ls.spacing), H.Bytes(e->ls.origin, sizeof e->ls.origin);
      H.Vector(e->ls.phi);
    } else if (!e->HasSH()) {
      H.Text("sphere");
      H.Value(e->radius);
    } else {
      H.Text("sh");
      H.Value(e->sh_degree), H.Vector(e->sh_coeffs), H.Bytes(e->sh_affine, sizeof e->sh_affine), H.Bytes(e->sh_offset, sizeof e->sh_offset);
    }
  }
  return H.Hex();
}

std::string TemplateCachePath(const std::string &library, const std::string &opt, const std::string &key)
{
  if (opt == "none") return "";
  std::string stem = library;
  if (stem.size() > 3 && stem.compare(stem.size() - 3, 3, ".h5") == 0) stem.resize(stem.size() - 3);
  const std::string name = stem + ".templates-" + key.substr(0, 16) + ".h5";
  if (opt.empty()) return name;
  if (opt.back() == '/' || IsDir(opt)) {
    const size_t slash = name.rfind('/');
    return opt + (opt.back() == '/' ? "" : "/") + (slash == std::string::npos ? name : name.substr(slash + 1));
  }
  return opt;
}

PetscErrorCode TemplateCacheWrite(const std::string &path, const std::string &key, const std::vector<LSTemplateParts> &parts)
{
  PetscFunctionBegin;
  // A temporary of this process's own: runs that start together each write a whole file and the
  // last rename wins; a reader only ever opens a complete one.
  const std::string suffix = ".tmp." + std::to_string((long long)getpid());
  PetscCall(WriteAtomic(PETSC_COMM_SELF, path, suffix.c_str(), [&](const std::string &tmp) -> PetscErrorCode {
    PetscFunctionBegin;
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    hid_t f = H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    PetscCheck(f >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "Cannot create template cache %s (is the folder there and writable?)", tmp.c_str());
    bool ok = PutText(f, "format", TEMPLATE_CACHE_FORMAT) >= 0 && PutLong(f, "version", TEMPLATE_CACHE_VERSION) >= 0 && PutText(f, "key", key) >= 0 &&
              PutLong(f, "ls_build_version", LS_BUILD_VERSION) >= 0 && PutLong(f, "count", (long long)parts.size()) >= 0;
    for (size_t i = 0; ok && i < parts.size(); ++i) {
      const LSTemplateParts &p = parts[i];
      char                   name[32];
      std::snprintf(name, sizeof name, "t%05zu", i);
      hid_t g = H5Gcreate2(f, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
      if (g < 0) {
        ok = false;
        break;
      }
      std::vector<double> head, nodes, cl;
      std::vector<long long> range;
      PackHead(p, &head);
      for (auto *v : {&p.nodes.x, &p.nodes.y, &p.nodes.z, &p.nodes.w}) nodes.insert(nodes.end(), v->begin(), v->end());
      if (!Interleaved(p.nodes)) nodes.insert(nodes.end(), p.nodes.xyzw.begin(), p.nodes.xyzw.end());
      for (auto &c : p.nodes.clusters) cl.insert(cl.end(), {c.c[0], c.c[1], c.c[2], c.r}), range.insert(range.end(), {(long long)c.begin, (long long)c.end});
      const uint64_t sum = Checksum(head, p, range);
      long long      s;
      std::memcpy(&s, &sum, sizeof s);
      const hid_t D = H5T_NATIVE_DOUBLE;
      ok = PutData(g, "head", D, head.data(), head.size()) >= 0 && PutData(g, "phi", D, p.grid.v.data(), p.grid.v.size()) >= 0 &&
           PutData(g, "nodes", D, nodes.data(), nodes.size()) >= 0 && PutData(g, "clusters", D, cl.data(), cl.size()) >= 0 &&
           PutData(g, "cluster_range", H5T_NATIVE_LLONG, range.data(), range.size()) >= 0 && PutLong(g, "checksum", s) >= 0;
      if (H5Gclose(g) < 0) ok = false;
    }
    if (H5Fclose(f) < 0) ok = false;
    PetscCheck(ok, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "Writing template cache %s failed (disk full?)", tmp.c_str());
    PetscFunctionReturn(0);
  }));
  PetscFunctionReturn(0);
}

PetscErrorCode TemplateCacheRead(const std::string &path, const std::string &key, size_t n, std::vector<LSTemplateParts> *parts)
{
  PetscFunctionBegin;
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  PetscCheck(access(path.c_str(), R_OK) == 0, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "Template cache %s cannot be read", path.c_str());
  PetscCheck(H5Fis_hdf5(path.c_str()) > 0, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "Template cache %s is not an HDF5 file (truncated or corrupt)", path.c_str());
  hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  PetscCheck(f >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "Template cache %s cannot be opened as HDF5 (truncated or corrupt)", path.c_str());
  std::string fmt, k, why;
  long long   ver = -1, bver = -1, count = -1;
  if (!GetText(f, "format", &fmt) || fmt != TEMPLATE_CACHE_FORMAT) why = "it is not a ReefDEM template cache";
  else if (!GetLong(f, "version", &ver) || ver != TEMPLATE_CACHE_VERSION) why = "it has format version " + std::to_string(ver) + ", this build reads " + std::to_string(TEMPLATE_CACHE_VERSION);
  else if (!GetLong(f, "ls_build_version", &bver) || bver != LS_BUILD_VERSION)
    why = "it was made by LS build version " + std::to_string(bver) + ", this build is " + std::to_string(LS_BUILD_VERSION);
  else if (!GetText(f, "key", &k) || k != key) why = "its key " + k + " is not this library's and options' " + key;
  else if (!GetLong(f, "count", &count) || count != (long long)n) why = "it holds " + std::to_string(count) + " templates, the library " + std::to_string(n);
  std::vector<LSTemplateParts> out(why.empty() ? n : 0);
  for (size_t i = 0; why.empty() && i < n; ++i) {
    LSTemplateParts &p = out[i];
    char             name[32];
    std::snprintf(name, sizeof name, "t%05zu", i);
    hid_t g = H5Lexists(f, name, H5P_DEFAULT) > 0 ? H5Gopen2(f, name, H5P_DEFAULT) : -1;
    if (g < 0) {
      why = std::string("group ") + name + " is missing";
      break;
    }
    std::vector<double>    head(HEAD_N), nodes, cl;
    std::vector<long long> range;
    size_t                 nn = 0, nc = 0, nq = 0;
    long long              s  = 0;
    bool                   il = false;
    bool                   ok = GetData(g, "head", H5T_NATIVE_DOUBLE, head.data(), HEAD_N) && UnpackHead(head, &p, &nn, &nc, &nq, &il);
    if (ok) {
      p.grid.v.resize(p.grid.Size()), nodes.resize(4 * nn + (il ? 0 : nq)), cl.resize(4 * nc), range.resize(2 * nc);
      ok = GetData(g, "phi", H5T_NATIVE_DOUBLE, p.grid.v.data(), p.grid.v.size()) && GetData(g, "nodes", H5T_NATIVE_DOUBLE, nodes.data(), nodes.size()) &&
           GetData(g, "clusters", H5T_NATIVE_DOUBLE, cl.data(), cl.size()) && GetData(g, "cluster_range", H5T_NATIVE_LLONG, range.data(), range.size()) &&
           GetLong(g, "checksum", &s);
    }
    H5Gclose(g);
    if (!ok) {
      why = std::string("group ") + name + " is incomplete or unreadable";
      break;
    }
    auto cut = [&](size_t at, size_t len) { return std::vector<double>(nodes.begin() + at, nodes.begin() + at + len); };
    p.nodes.x = cut(0, nn), p.nodes.y = cut(nn, nn), p.nodes.z = cut(2 * nn, nn), p.nodes.w = cut(3 * nn, nn);
    if (il) {
      p.nodes.xyzw.resize(4 * nn);
      for (size_t q = 0; q < nn; ++q) p.nodes.xyzw[4 * q] = p.nodes.x[q], p.nodes.xyzw[4 * q + 1] = p.nodes.y[q], p.nodes.xyzw[4 * q + 2] = p.nodes.z[q], p.nodes.xyzw[4 * q + 3] = p.nodes.w[q];
    } else p.nodes.xyzw = cut(4 * nn, nq);
    p.nodes.clusters.resize(nc);
    for (size_t c = 0; c < nc; ++c) {
      NodeCluster &C = p.nodes.clusters[c];
      for (int a = 0; a < 3; ++a) C.c[a] = cl[4 * c + a];
      C.r = cl[4 * c + 3], C.begin = (PetscInt)range[2 * c], C.end = (PetscInt)range[2 * c + 1];
      if (!(C.begin >= 0 && C.begin <= C.end && (size_t)C.end <= nn)) ok = false;
    }
    const uint64_t sum = Checksum(head, p, range);
    long long      want;
    std::memcpy(&want, &sum, sizeof want);
    if (!ok || want != s) why = std::string("group ") + name + " fails its checksum (corrupt)";
  }
  H5Fclose(f);
  PetscCheck(why.empty(), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "Template cache %s is not used: %s", path.c_str(), why.c_str());
  *parts = std::move(out);
  PetscFunctionReturn(0);
}

PetscErrorCode ShapeLibraryBuildMany_LS(MPI_Comm comm, const char prefix[], const std::string &path, const std::vector<const ShapeLibraryEntry *> &entries,
                                        std::vector<std::shared_ptr<ShapeTemplate>> *t)
{
  char        opt[PETSC_MAX_PATH_LEN] = "";
  PetscBool   view                    = PETSC_FALSE;
  PetscMPIInt rank;
  LSBuildSpec base;
  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscOptionsBegin(comm, prefix, "Template cache of a shape library built as LS", "ShapeLibrary");
  PetscCall(PetscOptionsString("-shape_cache", "Cache of built LS templates: FILE, DIR/ or none (default: LIB.templates-KEY.h5 beside the library)", "ShapeLibraryBuildMany_LS", opt,
                               opt, sizeof opt, NULL));
  PetscCall(PetscOptionsBool("-shape_cache_view", "Say whether the templates came from the cache", "ShapeLibraryBuildMany_LS", view, &view, NULL));
  PetscOptionsEnd();
  PetscCall(LSBuildSpecFromOptions(comm, prefix, &base));
  std::string key, file;
  PetscCallCXX(key = TemplateCacheKeyLS(base, entries));
  PetscCallCXX(file = TemplateCachePath(path, opt, key));

  // Rank 0 tries the cache; every rank reads it once rank 0 found it whole, else every rank builds.
  std::vector<LSTemplateParts> parts;
  std::string                  why;
  int                          hit = 0;
  PetscLogDouble               t0, t1, t2;
  PetscCall(PetscTime(&t0));
  if (rank == 0 && !file.empty() && access(file.c_str(), F_OK) == 0) {
    hit = !CallQuietly([&]() { return TemplateCacheRead(file, key, entries.size(), &parts); }, &why);
    if (!hit) PetscCall(PetscFPrintf(PETSC_COMM_SELF, PETSC_STDERR, "WARNING: %s; rebuilding the templates\n", why.c_str()));
  }
  PetscCallMPI(MPI_Bcast(&hit, 1, MPI_INT, 0, comm));
  int mine = hit;
  if (hit && rank != 0) mine = !CallQuietly([&]() { return TemplateCacheRead(file, key, entries.size(), &parts); }, &why);
  if (!mine) {
    PetscCallCXX(parts.assign(entries.size(), LSTemplateParts()));
    for (size_t i = 0; i < entries.size(); ++i) {
      LSBuildSpec sp;
      std::string err;
      const PetscErrorCode ierr = CallQuietly(
        [&]() -> PetscErrorCode {
          PetscFunctionBegin;
          PetscCall(ShapeLibraryLSSpec(PETSC_COMM_SELF, prefix, *entries[i], &sp));
          PetscCall(LSTemplateBuildParts(PETSC_COMM_SELF, sp, &parts[i]));
          PetscFunctionReturn(0);
        },
        &err);
      PetscCheck(!ierr, comm, ierr, "Shape library %s, group %s (built as ls): %s", path.c_str(), entries[i]->name.c_str(), err.c_str());
    }
  }
  PetscCall(PetscTime(&t1));
  if (rank == 0 && !hit && !file.empty()) {
    const PetscErrorCode ierr = CallQuietly([&]() { return TemplateCacheWrite(file, key, parts); }, &why);
    if (ierr) PetscCall(PetscFPrintf(PETSC_COMM_SELF, PETSC_STDERR, "WARNING: the LS templates are not cached: %s (-shape_cache DIR/ puts the cache elsewhere)\n", why.c_str()));
    else if (view) PetscCall(PetscPrintf(PETSC_COMM_SELF, "template cache %s: built %zu LS templates in %.2f s and wrote them\n", file.c_str(), entries.size(), t1 - t0));
  }
  if (view && rank == 0 && hit) PetscCall(PetscPrintf(PETSC_COMM_SELF, "template cache %s: read %zu LS templates in %.2f s\n", file.c_str(), entries.size(), t1 - t0));
  if (view && rank == 0 && file.empty()) PetscCall(PetscPrintf(PETSC_COMM_SELF, "template cache off: built %zu LS templates in %.2f s\n", entries.size(), t1 - t0));

  // The cheap, deterministic rest of each build: storage precision, band, name.
  PetscCallCXX(t->assign(entries.size(), nullptr));
  for (size_t i = 0; i < entries.size(); ++i) {
    LSBuildSpec sp = base;
    sp.name        = entries[i]->name;
    sp.from        = entries[i]->HasLS() ? "grid" : !entries[i]->HasSH() ? "sphere" : "mesh";
    PetscCall(LSTemplateFromParts(sp, parts[i], &(*t)[i]));
  }
  PetscCall(PetscTime(&t2));
  if (view && rank == 0) PetscCall(PetscPrintf(PETSC_COMM_SELF, "template cache: storage precision applied in %.2f s\n", t2 - t1));
  PetscFunctionReturn(0);
}

} // namespace reef
