// HDF5 snapshots (PetscViewerHDF5, one file per run, one group per output
// time) with an XDMF sidecar for ParaView, and exact checkpoints.
#include <reef/private/narrowphase.hpp>
#include <reef/atomicfile.hpp>
#include <reef/private/simimpl.hpp>

#include <petscviewerhdf5.h>

#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include <chrono>
#include <cstdio>
#include <functional>
#include <sys/statvfs.h>
#include <map>
#include <random>
#include <unistd.h>
#include <sstream>
#include <unordered_map>

namespace reef {

namespace {

// Writes n rows of bs values (row-major, from `get`) as dataset `name` of the current group.
extern std::string io_dataset;

template <class Get>
PetscErrorCode WriteRows(MPI_Comm comm, PetscViewer v, const char name[], PetscInt n, PetscInt bs, Get get)
{
  Vec          x;
  PetscScalar *a;
  PetscFunctionBegin;
  {
    char *g = nullptr;
    PetscCall(PetscViewerHDF5GetGroup(v, NULL, &g));
    io_dataset = std::string("dataset ") + (g && std::strcmp(g, "/") ? g : "") + "/" + name;
    PetscCall(PetscFree(g));
  }
  PetscCall(VecCreate(comm, &x));
  PetscCall(VecSetSizes(x, n * bs, PETSC_DETERMINE));
  PetscCall(VecSetBlockSize(x, bs));
  PetscCall(VecSetType(x, VECMPI));
  PetscCall(PetscObjectSetName((PetscObject)x, name));
  PetscCall(VecGetArray(x, &a));
  for (PetscInt i = 0; i < n; ++i)
    for (PetscInt k = 0; k < bs; ++k) a[i * bs + k] = get(i, k);
  PetscCall(VecRestoreArray(x, &a));
  PetscCall(VecView(x, v));
  PetscCall(VecDestroy(&x));
  PetscFunctionReturn(0);
}

// Reads dataset `name` of the current group into rows of bs values (this rank's share).
PetscErrorCode ReadRows(MPI_Comm comm, PetscViewer v, const char name[], PetscInt bs, std::vector<double> &out)
{
  Vec                x;
  const PetscScalar *a;
  PetscInt           n;
  PetscFunctionBegin;
  PetscCall(VecCreate(comm, &x));
  PetscCall(VecSetBlockSize(x, bs));
  PetscCall(VecSetType(x, VECMPI));
  PetscCall(PetscObjectSetName((PetscObject)x, name));
  PetscCall(VecLoad(x, v));
  PetscCall(VecGetLocalSize(x, &n));
  PetscCall(VecGetArrayRead(x, &a));
  out.assign(a, a + n);
  PetscCall(VecRestoreArrayRead(x, &a));
  PetscCall(VecDestroy(&x));
  PetscFunctionReturn(0);
}

// The rows every rank read, on every rank (in rank order).
PetscErrorCode AllGatherRows(MPI_Comm comm, const std::vector<double> &mine, std::vector<double> &all)
{
  PetscMPIInt size;
  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  int              n = (int)mine.size();
  std::vector<int> cnt(size), dsp(size + 1, 0);
  PetscCallMPI(MPI_Allgather(&n, 1, MPI_INT, cnt.data(), 1, MPI_INT, comm));
  for (int r = 0; r < size; ++r) dsp[r + 1] = dsp[r] + cnt[r];
  all.resize(dsp[size]);
  PetscCallMPI(MPI_Allgatherv(mine.data(), n, MPI_DOUBLE, all.data(), cnt.data(), dsp.data(), MPI_DOUBLE, comm));
  PetscFunctionReturn(0);
}

// Why a row of /checkpoint/state is not one ReefDEM writes ("" if it is one):
// x v w q f t (19 reals), shape, flags, gid.
std::string BadStateRow(const double *r, PetscInt nshapes, double next_gid)
{
  static const char *what[] = {"position", "velocity", "angular velocity", "quaternion", "force", "torque"};
  static const int   first[] = {0, 3, 6, 9, 13, 16, 19};
  char               b[256];
  for (int g = 0; g < 6; ++g)
    for (int k = first[g]; k < first[g + 1]; ++k)
      if (!std::isfinite(r[k])) return std::string("its ") + what[g] + " is not finite";
  const double nq = std::sqrt(r[9] * r[9] + r[10] * r[10] + r[11] * r[11] + r[12] * r[12]);
  if (!(std::fabs(nq - 1) <= 1e-6)) {
    std::snprintf(b, sizeof b, "its orientation quaternion (%g, %g, %g, %g) has norm %g, not 1", r[9], r[10], r[11], r[12], nq);
    return b;
  }
  auto integer = [](double x) { return std::isfinite(x) && x == std::floor(x); };
  if (!integer(r[19]) || r[19] < 0) {
    std::snprintf(b, sizeof b, "its shape index %g is not an integer >= 0", r[19]);
    return b;
  }
  if (r[19] >= (double)nshapes) {
    std::snprintf(b, sizeof b, "it refers to shape %.0f, but this run defines %" PetscInt_FMT " shapes", r[19], nshapes);
    return b;
  }
  if (!integer(r[20]) || r[20] < 0 || ((long long)r[20] & ~(long long)PARTICLE_FIXED)) {
    std::snprintf(b, sizeof b, "its flags %g are not a known combination (0: free, %d: fixed)", r[20], (int)PARTICLE_FIXED);
    return b;
  }
  if (!integer(r[21]) || r[21] < 0 || r[21] >= next_gid) {
    std::snprintf(b, sizeof b, "its gid %g is not an integer id in [0, %.0f) (next_gid)", r[21], next_gid);
    return b;
  }
  return "";
}

std::string Basename(const std::string &p)
{
  const size_t s = p.find_last_of('/');
  return s == std::string::npos ? p : p.substr(s + 1);
}

} // namespace

namespace {
ShapeSurfaceFn surface_fn = nullptr;
constexpr PetscInt FROZEN_ROW = 22; // gid a, gid b, keys a b, plane point, f, ta, tb, touching, nodes, depth, normal

} // namespace

void           SetShapeSurfaceFunction(ShapeSurfaceFn fn) { surface_fn = fn; }
ShapeSurfaceFn GetShapeSurfaceFunction() { return surface_fn; }

bool SimImpl::WantSurfaces() const
{
  bool round = true;
  for (PetscInt s = 0; s < lib_.Size(); ++s) round = round && NarrowPhaseKindOps(lib_[s].kind).isotropic;
  return out_.output_surfaces && !round && surface_fn;
}

namespace {

// Writes a 2-D dataset rows x cols of native type `mem` (stored as `file`) at loc/name; false on failure.
bool H5Write2(hid_t loc, const char name[], hid_t file, hid_t mem, hsize_t rows, hsize_t cols, const void *data)
{
  const hsize_t dims[2] = {rows, cols};
  const hid_t   sp      = H5Screate_simple(cols > 1 ? 2 : 1, dims, nullptr);
  if (sp < 0) return false;
  const hid_t d = H5Dcreate2(loc, name, file, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  bool        ok = d >= 0 && (rows == 0 || H5Dwrite(d, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) >= 0);
  if (d >= 0) H5Dclose(d);
  H5Sclose(sp);
  return ok;
}

// A string attribute of loc ("" if it has none or it is not a string).
std::string H5ReadStringAttr(hid_t loc, const char name[])
{
  std::string v;
  if (H5Aexists(loc, name) <= 0) return v;
  const hid_t a = H5Aopen(loc, name, H5P_DEFAULT), ty = a >= 0 ? H5Aget_type(a) : -1;
  if (ty >= 0 && H5Tget_class(ty) == H5T_STRING && !H5Tis_variable_str(ty)) {
    std::vector<char> b(H5Tget_size(ty) + 1, 0);
    const hid_t       mt = H5Tcopy(ty);
    if (H5Aread(a, mt, b.data()) >= 0) v = b.data();
    H5Tclose(mt);
  }
  if (ty >= 0) H5Tclose(ty);
  if (a >= 0) H5Aclose(a);
  return v;
}

// A new series id: 16 hex digits from the clock, the process and the random device.
std::string NewSeriesId()
{
  std::random_device rd;
  const uint64_t     h = ((uint64_t)rd() << 32 ^ (uint64_t)rd()) ^ (uint64_t)std::chrono::steady_clock::now().time_since_epoch().count() * 1099511628211ull ^ (uint64_t)getpid();
  char               b[17];
  std::snprintf(b, sizeof b, "%016llx", (unsigned long long)h);
  return b;
}

bool H5WriteStringAttr(hid_t loc, const char name[], const std::string &v)
{
  const hid_t ty = H5Tcopy(H5T_C_S1);
  H5Tset_size(ty, std::max<size_t>(1, v.size()));
  const hid_t sp = H5Screate(H5S_SCALAR), a = H5Acreate2(loc, name, ty, sp, H5P_DEFAULT, H5P_DEFAULT);
  const bool  ok = a >= 0 && H5Awrite(a, ty, v.empty() ? " " : v.c_str()) >= 0;
  if (a >= 0) H5Aclose(a);
  H5Sclose(sp), H5Tclose(ty);
  return ok;
}

} // namespace

// Grain surfaces of the current state: every template's viewer mesh once in /shapes/template_NNN
// (vertices in the body frame, triangles), and in group/surface the mesh of every grain placed by
// its position and orientation (x + R(q) v), grains in gid order, with per-triangle shape and gid.
// Rank 0 gathers (gid, shape, x, q) and writes; sn gets the counts.
PetscErrorCode SimImpl::WriteSurfaces(const std::string &group, SnapshotInfo *sn)
{
  const int           W = 9; // gid, shape, x[3], q[4]
  std::vector<double> mine((size_t)n_owned_ * W), all;
  PetscFunctionBegin;
  for (PetscInt i = 0; i < n_owned_; ++i) {
    double *r = &mine[(size_t)i * W];
    r[0] = (double)fl_.gid[i], r[1] = (double)fl_.shape[i];
    for (int k = 0; k < 3; ++k) r[2 + k] = fl_.x[3 * i + k];
    for (int k = 0; k < 4; ++k) r[5 + k] = fl_.q[4 * i + k];
  }
  int              nl = (int)mine.size();
  std::vector<int> cnt(size_), dsp(size_ + 1, 0);
  PetscCallMPI(MPI_Gather(&nl, 1, MPI_INT, cnt.data(), 1, MPI_INT, 0, comm_));
  if (rank_ == 0) {
    for (int r = 0; r < size_; ++r) dsp[r + 1] = dsp[r] + cnt[r];
    all.resize((size_t)dsp[size_]);
  }
  PetscCallMPI(MPI_Gatherv(mine.data(), nl, MPI_DOUBLE, all.data(), cnt.data(), dsp.data(), MPI_DOUBLE, 0, comm_));
  long long   counts[2] = {0, 0};
  char        err[256]  = "";
  if (rank_ == 0) {
    for (PetscInt s = (PetscInt)surf_x_.size(); s < lib_.Size(); ++s) {
      surf_x_.emplace_back(), surf_tri_.emplace_back();
      PetscCall(surface_fn(lib_[s], out_.surface_cells, &surf_x_.back(), &surf_tri_.back()));
    }
    const size_t        np = all.size() / W;
    std::vector<size_t> order(np);
    for (size_t p = 0; p < np; ++p) order[p] = p;
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return all[a * W] < all[b * W]; });
    long long nv = 0, nt = 0;
    for (size_t p = 0; p < np; ++p) {
      const PetscInt s = (PetscInt)all[p * W + 1];
      nv += (long long)surf_x_[s].size() / 3, nt += (long long)surf_tri_[s].size() / 3;
    }
    std::vector<float>     X((size_t)nv * 3);
    std::vector<long long> T((size_t)nt * 3), tshape((size_t)nt), tgid((size_t)nt);
    long long              v0 = 0, t0 = 0;
    for (size_t q = 0; q < np; ++q) {
      const double  *r = &all[order[q] * W];
      const PetscInt s = (PetscInt)r[1];
      const double   x = r[5], y = r[6], z = r[7], w = r[8];
      const double   R[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - z * w),     2 * (x * z + y * w),
                             2 * (x * y + z * w),     1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
                             2 * (x * z - y * w),     2 * (y * z + x * w),     1 - 2 * (x * x + y * y)}; // body -> world, as the contact kernels use it
      const std::vector<double>        &bx = surf_x_[s];
      const std::vector<std::uint32_t> &bt = surf_tri_[s];
      for (size_t v = 0; v < bx.size() / 3; ++v)
        for (int a = 0; a < 3; ++a) X[(size_t)(3 * (v0 + (long long)v) + a)] = (float)(r[2 + a] + R[3 * a] * bx[3 * v] + R[3 * a + 1] * bx[3 * v + 1] + R[3 * a + 2] * bx[3 * v + 2]);
      for (size_t t = 0; t < bt.size() / 3; ++t) {
        for (int a = 0; a < 3; ++a) T[(size_t)(3 * (t0 + (long long)t) + a)] = v0 + bt[3 * t + a];
        tshape[(size_t)(t0 + (long long)t)] = s, tgid[(size_t)(t0 + (long long)t)] = (long long)r[0];
      }
      v0 += (long long)bx.size() / 3, t0 += (long long)bt.size() / 3;
    }
    H5E_auto2_t fn;
    void       *data;
    H5Eget_auto2(H5E_DEFAULT, &fn, &data);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); // failures are reported below, by name
    const hid_t f  = H5Fopen(out_.output_file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    bool        ok = f >= 0;
    if (ok && H5Lexists(f, "shapes", H5P_DEFAULT) <= 0) {
      const hid_t g = H5Gcreate2(f, "shapes", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
      ok            = g >= 0;
      for (PetscInt s = 0; ok && s < lib_.Size(); ++s) {
        char name[32];
        PetscCall(PetscSNPrintf(name, sizeof(name), "template_%03" PetscInt_FMT, s));
        const hid_t ts = H5Gcreate2(g, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
        ok             = ts >= 0 && H5Write2(ts, "vertices", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, surf_x_[s].size() / 3, 3, surf_x_[s].data()) &&
             H5Write2(ts, "triangles", H5T_STD_U32LE, H5T_NATIVE_UINT32, surf_tri_[s].size() / 3, 3, surf_tri_[s].data()) && H5WriteStringAttr(ts, "type", lib_[s].type) &&
             H5WriteStringAttr(ts, "name", lib_[s].name) && H5WriteStringAttr(ts, "hash", ShapeTemplateHash(lib_[s]));
        if (ts >= 0) H5Gclose(ts);
      }
      if (g >= 0) H5Gclose(g);
    }
    if (ok) {
      const hid_t g = H5Gcreate2(f, (group + "/surface").c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
      // 32-bit indices and shape ids while they fit (the .xmf says which): 24 instead of 40 bytes a triangle.
      const bool           small = nv < 2147483647LL;
      std::vector<int32_t> T32, S32;
      if (small) {
        T32.assign(T.begin(), T.end()), S32.assign(tshape.begin(), tshape.end());
        std::vector<long long>().swap(T);
      }
      ok = g >= 0 && H5Write2(g, "vertices", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, (hsize_t)nv, 3, X.data()) &&
           (small ? H5Write2(g, "triangles", H5T_STD_I32LE, H5T_NATIVE_INT32, (hsize_t)nt, 3, T32.data()) && H5Write2(g, "shape", H5T_STD_I32LE, H5T_NATIVE_INT32, (hsize_t)nt, 1, S32.data())
                  : H5Write2(g, "triangles", H5T_STD_I64LE, H5T_NATIVE_LLONG, (hsize_t)nt, 3, T.data()) && H5Write2(g, "shape", H5T_STD_I64LE, H5T_NATIVE_LLONG, (hsize_t)nt, 1, tshape.data())) &&
           H5Write2(g, "gid", H5T_STD_I64LE, H5T_NATIVE_LLONG, (hsize_t)nt, 1, tgid.data());
      if (g >= 0) H5Gclose(g);
    }
    if (f >= 0 && H5Fclose(f) < 0) ok = false;
    H5Eset_auto2(H5E_DEFAULT, fn, data);
    if (!ok) PetscCall(PetscSNPrintf(err, sizeof(err), "cannot write the grain surfaces of %s into %s (-output_file)", group.c_str(), out_.output_file.c_str()));
    counts[0] = nv, counts[1] = nt;
  }
  PetscCallMPI(MPI_Bcast(err, sizeof(err), MPI_CHAR, 0, comm_));
  PetscCheck(!err[0], comm_, PETSC_ERR_FILE_WRITE, "%s", err);
  PetscCallMPI(MPI_Bcast(counts, 2, MPI_LONG_LONG, 0, comm_));
  sn->surf_nv = counts[0], sn->surf_nt = counts[1];
  PetscFunctionReturn(0);
}

// The fields a snapshot holds: -output_fields, and for non-spherical grains
// always the orientation and the shape index (a viewer needs them to draw the grains).
static std::vector<std::string> SnapshotFields(const std::vector<std::string> &asked, const ShapeLibrary &lib)
{
  std::vector<std::string> f = asked;
  bool                     round = true;
  for (PetscInt s = 0; s < lib.Size(); ++s) round = round && NarrowPhaseKindOps(lib[s].kind).isotropic;
  if (!round)
    for (const char *need : {"quaternion", "shape"})
      if (std::find(f.begin(), f.end(), need) == f.end()) f.push_back(need);
  return f;
}

namespace {

std::string io_dataset; // what a write was at when it failed

// Why writing `path` may have failed: a full file system, permissions, or else an I/O error.
std::string LikelyCause(const std::string &path)
{
  const size_t      s   = path.find_last_of('/');
  const std::string dir = s == std::string::npos ? "." : s == 0 ? "/" : path.substr(0, s);
  struct statvfs    fs;
  char              b[PETSC_MAX_PATH_LEN + 128];
  if (statvfs(dir.c_str(), &fs) == 0 && (double)fs.f_bavail * fs.f_frsize < 1048576.0) {
    std::snprintf(b, sizeof b, "the file system of %s is full (%.0f bytes free): free space or write elsewhere", dir.c_str(), (double)fs.f_bavail * fs.f_frsize);
    return b;
  }
  if (access(dir.c_str(), W_OK | X_OK) != 0) return "the folder " + dir + " is not writable (permissions)";
  if (access(path.c_str(), F_OK) == 0 && access(path.c_str(), W_OK) != 0) return path + " is not writable (permissions)";
  return "an I/O error of the file system (a quota, a network file system, a damaged disk)";
}

// Closes a viewer that a failed write left open (its errors are the failure's, already kept).
struct ViewerGuard {
  PetscViewer *v;
  ~ViewerGuard()
  {
    if (!*v) return;
    PetscPushErrorHandler(PetscReturnErrorHandler, NULL);
    PetscViewerDestroy(v);
    PetscPopErrorHandler();
  }
};

// Runs one write of `path` (given by `option`) of about `bytes` bytes; a failure on any rank
// is one error that names the file, the dataset it was at and the likely cause, instead of
// HDF5's trace. A write that cannot fit the free space is refused before it starts: an HDF5
// file that fails half-way cannot even be closed on a full disk.
PetscErrorCode NamedWrite(MPI_Comm comm, const char what[], const char option[], const std::string &path, double bytes, const std::function<PetscErrorCode()> &write)
{
  H5E_auto2_t fn;
  void       *data;
  PetscMPIInt rank;
  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  {
    double free_bytes = PETSC_MAX_REAL;
    if (rank == 0) {
      const size_t      s   = path.find_last_of('/');
      const std::string dir = s == std::string::npos ? "." : s == 0 ? "/" : path.substr(0, s);
      struct statvfs    fs;
      if (statvfs(dir.c_str(), &fs) == 0) free_bytes = (double)fs.f_bavail * fs.f_frsize;
    }
    PetscCallMPI(MPI_Bcast(&free_bytes, 1, MPI_DOUBLE, 0, comm));
    if (free_bytes < 1.1 * bytes + 65536) {
      char b[PETSC_MAX_PATH_LEN + 256];
      PetscCall(PetscSNPrintf(b, sizeof b, "writing %s to %s (%s) needs about %.0f bytes, but its file system has %.0f free (disk full?): nothing was written; free space or write elsewhere",
                              what, path.c_str(), option, bytes, free_bytes));
      SetOutputFailure(b);
      SETERRQ(comm, PETSC_ERR_FILE_WRITE, "%s", b);
    }
  }
  std::string          first_error;
  PetscCall(PetscLogEventBegin(REEF_Output, 0, 0, 0, 0));
  io_dataset.clear();
  H5Eget_auto2(H5E_DEFAULT, &fn, &data);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const PetscErrorCode ierr = CallQuietly(write, &first_error);
  H5Eset_auto2(H5E_DEFAULT, fn, data);
  PetscCall(PetscLogEventEnd(REEF_Output, 0, 0, 0, 0));
  int bad = ierr != 0, any = 0;
  PetscCallMPI(MPI_Allreduce(&bad, &any, 1, MPI_INT, MPI_MAX, comm));
  if (!any) PetscFunctionReturn(0);
  std::string mine, msg;
  if (bad) mine = "writing " + std::string(what) + " to " + path + " (" + option + ") failed" + (io_dataset.empty() ? "" : " at " + io_dataset) + ": " + first_error + ". Likely cause: " + LikelyCause(path);
  PetscCall(FirstMessage(comm, mine, &msg));
  SetOutputFailure(msg); // a run stops after it (SimImpl::Run), its summary says why
  SETERRQ(comm, PETSC_ERR_FILE_WRITE, "%s", msg.c_str());
}

} // namespace

PetscErrorCode SimImpl::WriteSnapshot()
{
  PetscFunctionBegin;
  PetscInt n = n_owned_, ntot = 0, width = 3;
  PetscCallMPI(MPI_Allreduce(&n, &ntot, 1, MPIU_INT, MPI_SUM, comm_));
  for (const std::string &f : SnapshotFields(out_.output_fields, lib_)) width += OutputFieldWidth(f);
  PetscCall(NamedWrite(comm_, "a snapshot", "-output_file", out_.output_file, 8.0 * width * ntot + 16384, [&]() { return WriteSnapshotNow(); }));
  PetscFunctionReturn(0);
}

PetscErrorCode SimImpl::WriteCheckpoint(const std::string &path)
{
  PetscFunctionBegin;
  double rows[2] = {(double)n_owned_, 0}, tot[2];
  for (auto &kv : history_.Map()) kv.second.ForEachRow([&](PetscInt, const double *) { rows[1] += 1; });
  PetscCallMPI(MPI_Allreduce(rows, tot, 2, MPI_DOUBLE, MPI_SUM, comm_));
  PetscCall(NamedWrite(comm_, "the checkpoint", "-checkpoint", path + ".tmp", 8.0 * (24 * tot[0] + 7 * tot[1]) + 65536, [&]() {
    // the previous checkpoint stays until the new one is whole; a broken new one goes
    return WriteAtomic(comm_, path, ".tmp", [&](const std::string &tmp) { return WriteCheckpointNow(tmp); });
  }));
  PetscFunctionReturn(0);
}

PetscErrorCode SimImpl::WriteSnapshotNow()
{
  PetscViewer v = nullptr;
  ViewerGuard vg{&v};
  char        grp[64];
  PetscInt    ntot;
  PetscFunctionBegin;
  if (!held_) PetscCall(GetFields());
  PetscCall(PetscSNPrintf(grp, sizeof(grp), "/snapshot_%06" PetscInt_FMT, step_));
  const std::vector<std::string> fields = SnapshotFields(out_.output_fields, lib_);
  PetscCall(PetscViewerHDF5Open(comm_, out_.output_file.c_str(), snapshot_list_.empty() ? FILE_MODE_WRITE : FILE_MODE_APPEND, &v));
  if (snapshot_list_.empty()) { // a new file: it records the series it holds
    if (out_.series.empty()) {
      if (rank_ == 0) PetscCallCXX(out_.series = NewSeriesId());
      out_.series.resize(16);
      PetscCallMPI(MPI_Bcast(&out_.series[0], 16, MPI_CHAR, 0, comm_));
    }
    PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "series", PETSC_STRING, out_.series.c_str()));
  }
  PetscCall(PetscViewerHDF5PushGroup(v, grp));
  const PetscInt n = n_owned_;
  PetscCall(WriteRows(comm_, v, "position", n, 3, [&](PetscInt i, PetscInt k) { return fl_.x[3 * i + k]; }));
  for (const std::string &f : fields) {
    const PetscReal *src = nullptr;
    PetscInt         bs  = 3;
    if (f == "velocity") src = fl_.v;
    else if (f == "omega") src = fl_.w;
    else if (f == "force") src = fl_.f;
    else if (f == "torque") src = fl_.t;
    else if (f == "quaternion") src = fl_.q, bs = 4;
    if (src) PetscCall(WriteRows(comm_, v, f.c_str(), n, bs, [&](PetscInt i, PetscInt k) { return src[bs * i + k]; }));
    else if (f == "shape") PetscCall(WriteRows(comm_, v, "shape", n, 1, [&](PetscInt i, PetscInt) { return (double)fl_.shape[i]; }));
    else if (f == "gid") PetscCall(WriteRows(comm_, v, "gid", n, 1, [&](PetscInt i, PetscInt) { return (double)fl_.gid[i]; }));
    else SETERRQ(comm_, PETSC_ERR_ARG_WRONG, "-output_fields: unknown field \"%s\"; valid fields are velocity, omega, quaternion, force, torque, shape, gid", f.c_str());
  }
  PetscCall(PetscViewerHDF5WriteAttribute(v, grp, "time", PETSC_REAL, &time_));
  PetscCall(PetscViewerHDF5WriteAttribute(v, grp, "step", PETSC_INT, &step_));
  PetscCall(PetscViewerHDF5PopGroup(v));
  PetscCall(PetscViewerDestroy(&v));
  PetscCallMPI(MPI_Allreduce(&n, &ntot, 1, MPIU_INT, MPI_SUM, comm_));
  SnapshotInfo sn{grp, time_, ntot, fields};
  if (WantSurfaces()) PetscCall(WriteSurfaces(grp, &sn));
  snapshot_list_.push_back(sn);
  PetscCall(WriteXdmf());
  PetscFunctionReturn(0);
}

// After a restart: the snapshots of -output_file up to the checkpoint's step
// stay (later ones, from a run that went on past the checkpoint, are unlinked),
// and new snapshots are appended to the same file and XDMF series. A file of
// another series (another run's snapshots) is refused before anything changes.
PetscErrorCode SimImpl::ReadSnapshotList()
{
  std::string packed; // group \t time \t n \t field,field \n ...
  PetscFunctionBegin;
  snapshot_list_.clear();
  std::string other; // why the file is not this series'
  if (rank_ == 0) {
    PetscBool exists;
    PetscCall(PetscTestFile(out_.output_file.c_str(), 'r', &exists));
    if (exists) {
      H5E_auto2_t fn;
      void       *data;
      H5Eget_auto2(H5E_DEFAULT, &fn, &data);
      H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
      const hid_t fr = H5Fis_hdf5(out_.output_file.c_str()) > 0 ? H5Fopen(out_.output_file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT) : -1;
      std::string there;
      if (fr >= 0) {
        there = H5ReadStringAttr(fr, "series");
        H5Fclose(fr);
      }
      H5Eset_auto2(H5E_DEFAULT, fn, data);
      if (fr < 0) other = "it is not an HDF5 file";
      else if (there.empty()) other = "it records no snapshot series (not written by this ReefDEM)";
      else if (there != out_.restart_series)
        other = "it holds the snapshots of another run (series " + there + "), while the checkpoint " +
                (out_.restart_series.empty() ? std::string("continues a run that wrote no snapshots") : "continues series " + out_.restart_series + (out_.restart_output.empty() ? "" : ", written to " + out_.restart_output));
      else out_.series = there;
    }
    if (exists && other.empty()) {
      const hid_t f = H5Fopen(out_.output_file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
      PetscCheck(f >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "-restart: cannot open the snapshot file %s (-output_file) to append to it", out_.output_file.c_str());
      std::vector<std::string> names;
      H5Literate(
        f, H5_INDEX_NAME, H5_ITER_INC, nullptr,
        [](hid_t, const char *name, const H5L_info_t *, void *data) -> herr_t {
          if (!std::strncmp(name, "snapshot_", 9)) static_cast<std::vector<std::string> *>(data)->push_back(name);
          return 0;
        },
        &names);
      std::ostringstream o;
      o.precision(17);
      for (const std::string &g : names) {
        const hid_t gid = H5Gopen2(f, g.c_str(), H5P_DEFAULT);
        int         st  = -1;
        double      t   = 0;
        if (H5Aexists(gid, "step") > 0) {
          const hid_t a = H5Aopen(gid, "step", H5P_DEFAULT);
          H5Aread(a, H5T_NATIVE_INT, &st);
          H5Aclose(a);
        }
        if (H5Aexists(gid, "time") > 0) {
          const hid_t a = H5Aopen(gid, "time", H5P_DEFAULT);
          H5Aread(a, H5T_NATIVE_DOUBLE, &t);
          H5Aclose(a);
        }
        std::vector<std::string> ds;
        H5Literate(
          gid, H5_INDEX_NAME, H5_ITER_INC, nullptr,
          [](hid_t, const char *name, const H5L_info_t *, void *data) -> herr_t {
            static_cast<std::vector<std::string> *>(data)->push_back(name);
            return 0;
          },
          &ds);
        hsize_t np = 0, snv = 0, snt = 0;
        if (H5Lexists(gid, "surface", H5P_DEFAULT) > 0 && H5Lexists(gid, "surface/vertices", H5P_DEFAULT) > 0 && H5Lexists(gid, "surface/triangles", H5P_DEFAULT) > 0)
          for (const char *nm : {"surface/vertices", "surface/triangles"}) {
            const hid_t d = H5Dopen2(gid, nm, H5P_DEFAULT), sp = H5Dget_space(d);
            hsize_t     dims[2] = {0, 0};
            H5Sget_simple_extent_dims(sp, dims, nullptr);
            (nm[8] == 'v' ? snv : snt) = dims[0];
            H5Sclose(sp), H5Dclose(d);
          }
        if (H5Lexists(gid, "position", H5P_DEFAULT) > 0) {
          const hid_t d = H5Dopen2(gid, "position", H5P_DEFAULT), sp = H5Dget_space(d);
          hsize_t     dims[2] = {0, 0};
          H5Sget_simple_extent_dims(sp, dims, nullptr);
          np = dims[0];
          H5Sclose(sp), H5Dclose(d);
        }
        H5Gclose(gid);
        if (st < 0 || st > step_ || np == 0) {
          H5Ldelete(f, g.c_str(), H5P_DEFAULT); // written after the checkpoint by a run that did not finish
          continue;
        }
        o << "/" << g << "\t" << t << "\t" << np << "\t" << snv << "\t" << snt << "\t";
        for (const std::string &d : ds)
          if (d != "position") o << d << ",";
        o << "\n";
      }
      H5Fclose(f);
      packed = o.str();
    }
  }
  PetscCall(FirstMessage(comm_, other, &other));
  PetscCheck(other.empty(), comm_, PETSC_ERR_FILE_UNEXPECTED,
             "-restart %s with -output_file %s: %s. Appending to it would drop its later snapshots and mix two runs in one series; nothing was changed. Give a new -output_file, "
             "or the one the run that wrote the checkpoint wrote to",
             out_.restart_file.c_str(), out_.output_file.c_str(), other.c_str());
  if (out_.series.empty()) out_.series = out_.restart_series;
  {
    long long sl = (long long)out_.series.size();
    PetscCallMPI(MPI_Bcast(&sl, 1, MPI_LONG_LONG, 0, comm_));
    out_.series.resize((size_t)sl);
    if (sl) PetscCallMPI(MPI_Bcast(&out_.series[0], (int)sl, MPI_CHAR, 0, comm_));
  }
  int len = (int)packed.size();
  PetscCallMPI(MPI_Bcast(&len, 1, MPI_INT, 0, comm_));
  packed.resize(len);
  PetscCallMPI(MPI_Bcast(packed.data(), len, MPI_CHAR, 0, comm_));
  std::istringstream in(packed);
  std::string        line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    SnapshotInfo       sn;
    std::string        t, n, snv, snt, fl, f;
    std::getline(ls, sn.group, '\t'), std::getline(ls, t, '\t'), std::getline(ls, n, '\t'), std::getline(ls, snv, '\t'), std::getline(ls, snt, '\t'), std::getline(ls, fl);
    sn.time = std::stod(t), sn.n = (PetscInt)std::stoll(n), sn.surf_nv = std::stoll(snv), sn.surf_nt = std::stoll(snt);
    std::istringstream fs(fl);
    while (std::getline(fs, f, ','))
      if (OutputFieldWidth(f) > 0) sn.fields.push_back(f);
    snapshot_list_.push_back(sn);
  }
  PetscFunctionReturn(0);
}

// The sidecar lists only snapshots that are complete on disk; rewritten atomically.
PetscErrorCode SimImpl::WriteXdmf()
{
  std::ostringstream s;
  PetscFunctionBegin;
  const std::string h5 = Basename(out_.output_file);
  s << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"2.0\">\n <Domain>\n  <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (const SnapshotInfo &sn : snapshot_list_) {
    s << "   <Grid Name=\"" << sn.group.substr(1) << "\" GridType=\"Uniform\">\n    <Time Value=\"" << sn.time << "\"/>\n";
    s << "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << sn.n << "\"/>\n";
    s << "    <Geometry GeometryType=\"XYZ\"><DataItem Dimensions=\"" << sn.n << " 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << h5 << ":" << sn.group
      << "/position</DataItem></Geometry>\n";
    for (const std::string &f : sn.fields) {
      const PetscInt bs = OutputFieldWidth(f);
      s << "    <Attribute Name=\"" << f << "\" AttributeType=\"" << (bs == 3 ? "Vector" : bs == 1 ? "Scalar" : "Matrix") << "\" Center=\"Node\"><DataItem Dimensions=\"" << sn.n;
      if (bs > 1) s << " " << bs;
      s << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << h5 << ":" << sn.group << "/" << f << "</DataItem></Attribute>\n";
    }
    s << "   </Grid>\n";
  }
  s << "  </Grid>\n";
  // Every grain as its surface (snapshots of non-spherical grains, -output_surfaces).
  bool surf = false;
  for (const SnapshotInfo &sn : snapshot_list_) surf = surf || sn.surf_nt > 0;
  if (surf) {
    s << "  <Grid Name=\"grains\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    for (const SnapshotInfo &sn : snapshot_list_) {
      if (sn.surf_nt <= 0) continue;
      const std::string d = h5 + ":" + sn.group + "/surface/";
      s << "   <Grid Name=\"" << sn.group.substr(1) << "_surface\" GridType=\"Uniform\">\n    <Time Value=\"" << sn.time << "\"/>\n";
      const int ip = sn.surf_nv < 2147483647LL ? 4 : 8; // as WriteSurfaces stores them
      s << "    <Topology TopologyType=\"Triangle\" NumberOfElements=\"" << sn.surf_nt << "\"><DataItem Dimensions=\"" << sn.surf_nt
        << " 3\" NumberType=\"Int\" Precision=\"" << ip << "\" Format=\"HDF\">" << d << "triangles</DataItem></Topology>\n";
      s << "    <Geometry GeometryType=\"XYZ\"><DataItem Dimensions=\"" << sn.surf_nv << " 3\" NumberType=\"Float\" Precision=\"4\" Format=\"HDF\">" << d
        << "vertices</DataItem></Geometry>\n";
      for (const char *a : {"shape", "gid"})
        s << "    <Attribute Name=\"" << a << "\" AttributeType=\"Scalar\" Center=\"Cell\"><DataItem Dimensions=\"" << sn.surf_nt << "\" NumberType=\"Int\" Precision=\""
          << (a[0] == 's' ? ip : 8) << "\" Format=\"HDF\">" << d << a << "</DataItem></Attribute>\n";
      s << "   </Grid>\n";
    }
    s << "  </Grid>\n";
  }
  s << " </Domain>\n</Xdmf>\n";
  std::string xmf = out_.output_file;
  const size_t dot = xmf.rfind(".h5");
  xmf = (dot != std::string::npos ? xmf.substr(0, dot) : xmf) + ".xmf";
  PetscCall(WriteFileAtomic(comm_, xmf, s.str()));
  PetscFunctionReturn(0);
}

// Everything needed to continue bit for bit: the state, the forces of the
// current state (the next step's first half kick uses them), and the
// tangential springs. Written to a temporary file, then renamed.
PetscErrorCode SimImpl::WriteCheckpointNow(const std::string &file)
{
  PetscViewer v = nullptr;
  ViewerGuard vg{&v};
  PetscFunctionBegin;
  if (!held_) PetscCall(GetFields());
  PetscCall(PetscViewerHDF5Open(comm_, file.c_str(), FILE_MODE_WRITE, &v));
  PetscCall(PetscViewerHDF5PushGroup(v, "/checkpoint"));
  const PetscInt n = n_owned_;
  PetscCall(WriteRows(comm_, v, "state", n, 22, [&](PetscInt i, PetscInt k) -> double {
    if (k < 3) return fl_.x[3 * i + k];
    if (k < 6) return fl_.v[3 * i + k - 3];
    if (k < 9) return fl_.w[3 * i + k - 6];
    if (k < 13) return fl_.q[4 * i + k - 9];
    if (k < 16) return fl_.f[3 * i + k - 13];
    if (k < 19) return fl_.t[3 * i + k - 16];
    if (k == 19) return (double)fl_.shape[i];
    if (k == 20) return (double)fl_.flags[i];
    return (double)fl_.gid[i];
  }));
  if (sleep_.On()) { // who is asleep, and the forces of the frozen pairs (a restart uses them as the run would)
    PetscCall(WriteRows(comm_, v, "calm", n, 1, [&](PetscInt i, PetscInt) -> double { return (double)fl_.calm[i]; }));
    std::vector<std::array<double, FROZEN_ROW>> fz;
    auto add = [&](uint64_t key, const FrozenPair &p) {
      if (!p.valid) return;
      fz.push_back({(double)(int32_t)(key >> 32), (double)(int32_t)(key & 0xffffffffu), (double)p.since_a, (double)p.since_b, p.plane_point[0], p.plane_point[1], p.plane_point[2],
                    p.f[0], p.f[1], p.f[2], p.ta[0], p.ta[1], p.ta[2], p.tb[0], p.tb[1], p.tb[2], (double)p.touching, (double)p.nodes, p.depth, p.n[0], p.n[1], p.n[2]});
    };
    inter_.ForEachFrozen(add);
    PetscInt nf = (PetscInt)fz.size(), gf;
    PetscCallMPI(MPI_Allreduce(&nf, &gf, 1, MPIU_INT, MPI_SUM, comm_));
    if (gf) PetscCall(WriteRows(comm_, v, "frozen", nf, FROZEN_ROW, [&](PetscInt i, PetscInt k) { return fz[i][k]; }));
    PetscCall(PetscViewerHDF5WriteAttribute(v, "/checkpoint", "frozen_rows", PETSC_INT, &gf));
  }
  std::vector<std::array<double, 7>> springs;
  for (auto &[key, e] : history_.Map())
    e.ForEachRow([&, key = key, stamp = e.stamp](PetscInt node, const double *s) {
      springs.push_back({(double)(int32_t)(key >> 32), (double)(int32_t)(key & 0xffffffffu), (double)stamp, (double)node, s[0], s[1], s[2]});
    });
  PetscInt nsp = (PetscInt)springs.size(), gsp;
  PetscCallMPI(MPI_Allreduce(&nsp, &gsp, 1, MPIU_INT, MPI_SUM, comm_));
  if (gsp) PetscCall(WriteRows(comm_, v, "history", nsp, 7, [&](PetscInt i, PetscInt k) { return springs[i][k]; }));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/checkpoint", "history_rows", PETSC_INT, &gsp));
  const double next = (double)next_gid_;
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/checkpoint", "time", PETSC_REAL, &time_));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/checkpoint", "step", PETSC_INT, &step_));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/checkpoint", "next_gid", PETSC_REAL, &next));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/checkpoint", "dt", PETSC_REAL, &dt_));
  if (!out_.series.empty()) { // the snapshot series a restart from it continues
    PetscCall(PetscViewerHDF5WriteAttribute(v, "/checkpoint", "output_series", PETSC_STRING, out_.series.c_str()));
    PetscCall(PetscViewerHDF5WriteAttribute(v, "/checkpoint", "output_file", PETSC_STRING, out_.output_file.c_str()));
  }
  // The scene it belongs to: a restart compares these (SimImpl::AllowRestartChanges).
  std::vector<std::pair<std::string, std::string>> scene;
  PetscInt                                         ntot;
  PetscCall(SceneDescription(&scene));
  PetscCallMPI(MPI_Allreduce(&n, &ntot, 1, MPIU_INT, MPI_SUM, comm_));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/checkpoint", "n_particles", PETSC_INT, &ntot));
  for (auto &[name, text] : scene) {
    const std::string key = "scene_" + name, val = name == "particles" ? std::to_string(ntot) : text;
    PetscCall(PetscViewerHDF5WriteAttribute(v, "/checkpoint", key.c_str(), PETSC_STRING, val.c_str()));
  }
  PetscCall(PetscViewerHDF5PopGroup(v));
  PetscCall(PetscViewerDestroy(&v));
  PetscFunctionReturn(0);
}

// A checkpoint is read as strictly as a shape library: every row and attribute must be
// one ReefDEM writes (finite, unit quaternions, known flags, ids unique and in range),
// else the restart stops, naming the file, the dataset, the row and the value.
PetscErrorCode SimImpl::CheckCheckpointContents(const std::string &path, const std::vector<double> &st, const std::vector<double> &calm, const std::vector<double> &hs,
                                            const std::vector<double> &fz, double next, double dt, PetscInt nstored)
{
  std::string bad, first;
  char        b[512];
  PetscFunctionBegin;
  // Attributes (the same on every rank).
  if (!(std::isfinite(time_) && time_ >= 0)) std::snprintf(b, sizeof b, "its time %g is not a finite time >= 0 s", time_), bad = b;
  else if (step_ < 0) std::snprintf(b, sizeof b, "its step %" PetscInt_FMT " is negative", step_), bad = b;
  else if ((step_ == 0) != (time_ == 0)) std::snprintf(b, sizeof b, "its step %" PetscInt_FMT " and time %g s do not go together (one is 0, the other not)", step_, time_), bad = b;
  else if (!(std::isfinite(dt) && dt > 0)) std::snprintf(b, sizeof b, "its dt %g is not a positive time step", dt), bad = b;
  else if (!(std::isfinite(next) && next >= 0 && next == std::floor(next) && next < 9.0e15)) std::snprintf(b, sizeof b, "its next_gid %g is not an integer id", next), bad = b;
  PetscCheck(bad.empty(), comm_, PETSC_ERR_FILE_UNEXPECTED, "-restart: checkpoint %s is damaged: in /checkpoint, %s. Restart from another checkpoint, or run anew", path.c_str(), bad.c_str());
  // Rows: this rank's share of /checkpoint/state, numbered as in the file.
  const PetscInt nrow = (PetscInt)(st.size() / 22);
  PetscInt       off = 0, total = 0;
  PetscCallMPI(MPI_Exscan(&nrow, &off, 1, MPIU_INT, MPI_SUM, comm_));
  if (rank_ == 0) off = 0;
  PetscCallMPI(MPI_Allreduce(&nrow, &total, 1, MPIU_INT, MPI_SUM, comm_));
  for (PetscInt i = 0; i < nrow && bad.empty(); ++i) {
    const std::string why = BadStateRow(&st[22 * (size_t)i], lib_.Size(), next);
    if (!why.empty()) std::snprintf(b, sizeof b, "/checkpoint/state row %" PetscInt_FMT ": %s", off + i, why.c_str()), bad = b;
    else if ((size_t)i < calm.size() && !(calm[i] >= 0 && calm[i] == std::floor(calm[i]) && calm[i] < 1e15))
      std::snprintf(b, sizeof b, "/checkpoint/calm row %" PetscInt_FMT ": %g is not a count of steps >= 0", off + i, calm[i]), bad = b;
  }
  auto gid_ok = [&](double g) { return std::isfinite(g) && g < next && g == std::floor(g); }; // a wall is -1 - its plane
  for (size_t r = 0; r + 7 <= hs.size() && bad.empty(); r += 7) {
    bool ok = gid_ok(hs[r]) && gid_ok(hs[r + 1]) && hs[r + 3] == std::floor(hs[r + 3]); // the node key may be any integer (a pair's own state)
    for (int k = 2; k < 7; ++k) ok = ok && std::isfinite(hs[r + k]);
    if (!ok) std::snprintf(b, sizeof b, "/checkpoint/history: a row (gids %g, %g, node key %g) is not a contact state of two particles", hs[r], hs[r + 1], hs[r + 3]), bad = b;
  }
  for (size_t r = 0; r + FROZEN_ROW <= fz.size() && bad.empty(); r += FROZEN_ROW) {
    bool ok = true;
    for (PetscInt k = 0; k < FROZEN_ROW; ++k) ok = ok && std::isfinite(fz[r + k]);
    if (!ok) std::snprintf(b, sizeof b, "/checkpoint/frozen: a row (gids %g, %g) is not finite", fz[r], fz[r + 1]), bad = b;
  }
  PetscCall(FirstMessage(comm_, bad, &first));
  PetscCheck(first.empty(), comm_, PETSC_ERR_FILE_UNEXPECTED, "-restart: checkpoint %s is damaged: %s. Restart from another checkpoint, or run anew", path.c_str(), first.c_str());
  PetscCheck(nstored <= 0 || nstored == total, comm_, PETSC_ERR_FILE_UNEXPECTED,
             "-restart: checkpoint %s is damaged: /checkpoint/state holds %" PetscInt_FMT " rows, but its n_particles says %" PetscInt_FMT ". Restart from another checkpoint, or run anew", path.c_str(),
             total, nstored);
  // Ids are unique over the whole file.
  std::vector<double> mine(nrow), all;
  for (PetscInt i = 0; i < nrow; ++i) mine[i] = st[22 * (size_t)i + 21];
  PetscCall(AllGatherRows(comm_, mine, all));
  std::vector<size_t> order(all.size());
  for (size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t c) { return all[a] < all[c] || (all[a] == all[c] && a < c); });
  for (size_t k = 1; k < order.size(); ++k)
    PetscCheck(all[order[k]] != all[order[k - 1]], comm_, PETSC_ERR_FILE_UNEXPECTED,
               "-restart: checkpoint %s is damaged: /checkpoint/state rows %zu and %zu both hold gid %.0f (ids are unique). Restart from another checkpoint, or run anew", path.c_str(),
               order[k - 1], order[k], all[order[k]]);
  PetscFunctionReturn(0);
}

PetscErrorCode SimImpl::ReadCheckpoint(const std::string &path)
{
  PetscViewer         v;
  std::vector<double> st, hs;
  PetscBool           exists;
  double              next, dt;
  PetscFunctionBegin;
  PetscCall(PetscTestFile(path.c_str(), 'r', &exists));
  PetscCheck(exists, comm_, PETSC_ERR_FILE_OPEN, "-restart: cannot read checkpoint file %s", path.c_str());
  {
    int ok = 1;
    if (rank_ == 0) {
      H5E_auto2_t fn;
      void       *data;
      H5Eget_auto2(H5E_DEFAULT, &fn, &data);
      H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); // a damaged file is reported below, by name
      ok = H5Fis_hdf5(path.c_str()) > 0;
      if (ok) {
        const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
        ok            = f >= 0 && H5Lexists(f, "checkpoint", H5P_DEFAULT) > 0 && H5Lexists(f, "checkpoint/state", H5P_DEFAULT) > 0;
        if (f >= 0) H5Fclose(f);
      }
      H5Eset_auto2(H5E_DEFAULT, fn, data);
    }
    PetscCallMPI(MPI_Bcast(&ok, 1, MPI_INT, 0, comm_));
    PetscCheck(ok, comm_, PETSC_ERR_FILE_UNEXPECTED, "-restart: %s is not a ReefDEM checkpoint (not HDF5, damaged, or without /checkpoint/state)", path.c_str());
  }
  PetscCall(PetscViewerHDF5Open(comm_, path.c_str(), FILE_MODE_READ, &v));
  PetscCall(PetscViewerHDF5PushGroup(v, "/checkpoint"));
  PetscCall(ReadRows(comm_, v, "state", 22, st));
  std::vector<double> calm, fz;
  {
    PetscBool has;
    PetscCall(PetscViewerHDF5HasDataset(v, "calm", &has));
    if (has) PetscCall(ReadRows(comm_, v, "calm", 1, calm));
    PetscCall(PetscViewerHDF5HasAttribute(v, "/checkpoint", "frozen_rows", &has));
    PetscInt gf = 0;
    if (has) PetscCall(PetscViewerHDF5ReadAttribute(v, "/checkpoint", "frozen_rows", PETSC_INT, NULL, &gf));
    if (gf) PetscCall(ReadRows(comm_, v, "frozen", FROZEN_ROW, fz));
  }
  PetscInt gsp = 0;
  PetscCall(PetscViewerHDF5ReadAttribute(v, "/checkpoint", "history_rows", PETSC_INT, NULL, &gsp));
  if (gsp) PetscCall(ReadRows(comm_, v, "history", 7, hs));
  PetscCall(PetscViewerHDF5ReadAttribute(v, "/checkpoint", "time", PETSC_REAL, NULL, &time_));
  PetscCall(PetscViewerHDF5ReadAttribute(v, "/checkpoint", "step", PETSC_INT, NULL, &step_));
  PetscCall(PetscViewerHDF5ReadAttribute(v, "/checkpoint", "next_gid", PETSC_REAL, NULL, &next));
  PetscCall(PetscViewerHDF5ReadAttribute(v, "/checkpoint", "dt", PETSC_REAL, NULL, &dt));
  out_.restart_series.clear(), out_.restart_output.clear();
  for (auto [key, dst] : {std::make_pair("output_series", &out_.restart_series), std::make_pair("output_file", &out_.restart_output)}) {
    PetscBool has;
    PetscCall(PetscViewerHDF5HasAttribute(v, "/checkpoint", key, &has));
    if (!has) continue;
    char *text = nullptr;
    PetscCall(PetscViewerHDF5ReadAttribute(v, "/checkpoint", key, PETSC_STRING, NULL, &text));
    *dst = text;
    PetscCall(PetscFree(text));
  }
  std::vector<std::pair<std::string, std::string>> scene, stored;
  PetscInt                                         nstored = 0;
  PetscCall(SceneDescription(&scene));
  for (auto &part : scene) {
    const std::string key = "scene_" + part.first;
    PetscBool         has;
    PetscCall(PetscViewerHDF5HasAttribute(v, "/checkpoint", key.c_str(), &has));
    if (!has) continue;
    char *text = nullptr;
    PetscCall(PetscViewerHDF5ReadAttribute(v, "/checkpoint", key.c_str(), PETSC_STRING, NULL, &text));
    stored.push_back({part.first, text});
    PetscCall(PetscFree(text));
  }
  {
    PetscBool has;
    PetscCall(PetscViewerHDF5HasAttribute(v, "/checkpoint", "n_particles", &has));
    if (has) PetscCall(PetscViewerHDF5ReadAttribute(v, "/checkpoint", "n_particles", PETSC_INT, NULL, &nstored));
  }
  PetscCall(PetscViewerHDF5PopGroup(v));
  PetscCall(PetscViewerDestroy(&v));
  PetscCall(CheckCheckpointContents(path, st, calm, hs, fz, next, dt, nstored));
  PetscCheck(dt == dt_ || out_.restart_allow.count("dt") || out_.restart_allow.count("all"), comm_, PETSC_ERR_ARG_WRONG,
             "Checkpoint %s was written with dt %g s, but this run has -dt %g s: an exact restart needs the same dt (-restart_allow dt to change it on purpose)", path.c_str(), dt, dt_);
  PetscCall(CheckScene(path, stored, nstored));
  pending_.clear();
  for (size_t r = 0; r + 22 <= st.size(); r += 22) {
    ParticleRecord p;
    for (int k = 0; k < 3; ++k) p.x[k] = st[r + k], p.v[k] = st[r + 3 + k], p.w[k] = st[r + 6 + k], p.f[k] = st[r + 13 + k], p.t[k] = st[r + 16 + k];
    for (int k = 0; k < 4; ++k) p.q[k] = st[r + 9 + k];
    p.shape = (PetscInt)st[r + 19], p.flags = (PetscInt)st[r + 20], p.gid = (int64_t)st[r + 21];
    if (r / 22 < calm.size()) p.calm = (PetscInt)calm[r / 22];
    pending_.push_back(p);
  }
  next_gid_ = (int64_t)next;
  // Every rank takes every spring; neighbour-list building keeps the ones it needs.
  std::vector<double> all;
  PetscCall(AllGatherRows(comm_, hs, all));
  std::map<std::pair<uint64_t, PetscInt>, std::array<double, 4>> springs; // dedupes pairs saved by two ranks
  for (size_t r = 0; r + 7 <= all.size(); r += 7) springs[{ContactHistory::Key((int64_t)all[r], (int64_t)all[r + 1]), (PetscInt)all[r + 3]}] = {all[r + 2], all[r + 4], all[r + 5], all[r + 6]};
  { // frozen pairs: every rank takes every row; the first rebuild keeps those of its candidates
    std::vector<double> fa;
    PetscCall(AllGatherRows(comm_, fz, fa));
    std::unordered_map<uint64_t, FrozenPair> kept;
    for (size_t r = 0; r + FROZEN_ROW <= fa.size(); r += FROZEN_ROW) {
      const double *a = &fa[r];
      FrozenPair    p;
      p.valid = true, p.since_a = (int64_t)a[2], p.since_b = (int64_t)a[3];
      for (int k = 0; k < 3; ++k) p.plane_point[k] = a[4 + k], p.f[k] = a[7 + k], p.ta[k] = a[10 + k], p.tb[k] = a[13 + k], p.n[k] = a[19 + k];
      p.touching = a[16] != 0, p.nodes = (PetscInt)a[17], p.depth = a[18];
      kept[ContactHistory::Key((int64_t)a[0], (int64_t)a[1])] = p;
    }
    inter_.SetRestartFrozen(std::move(kept));
  }
  history_.Map().clear();
  for (auto &[k, s] : springs) {
    auto &e = history_.Map()[k.first];
    e.stamp = (PetscInt)s[0];
    e.SetRow(k.second, &s[1]);
  }
  restarted_ = true;
  PetscFunctionReturn(0);
}

} // namespace reef
