// HDF5 snapshots (PetscViewerHDF5, one file per run, one group per output
// time) with an XDMF sidecar for ParaView, and exact checkpoints.
#include <reef/private/narrowphase.hpp>
#include <reef/sim.hpp>

#include <petscviewerhdf5.h>

#include <hdf5.h>

#include <algorithm>
#include <cstring>

#include <cstdio>
#include <map>
#include <sstream>
#include <unordered_map>

namespace reef {

namespace {

// Writes n rows of bs values (row-major, from `get`) as dataset `name` of the current group.
template <class Get>
PetscErrorCode WriteRows(MPI_Comm comm, PetscViewer v, const char name[], PetscInt n, PetscInt bs, Get get)
{
  Vec          x;
  PetscScalar *a;
  PetscFunctionBegin;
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

bool Sim::WantSurfaces() const
{
  bool round = true;
  for (PetscInt s = 0; s < lib_.Size(); ++s) round = round && NarrowPhaseKindOps(lib_[s].kind).isotropic;
  return output_surfaces_ && !round && surface_fn;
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
PetscErrorCode Sim::WriteSurfaces(const std::string &group, SnapshotInfo *sn)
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
      PetscCall(surface_fn(lib_[s], surface_cells_, &surf_x_.back(), &surf_tri_.back()));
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
    const hid_t f  = H5Fopen(output_file_.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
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
    if (!ok) PetscCall(PetscSNPrintf(err, sizeof(err), "cannot write the grain surfaces of %s into %s (-output_file)", group.c_str(), output_file_.c_str()));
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

PetscErrorCode Sim::WriteSnapshot()
{
  PetscViewer v;
  char        grp[64];
  PetscInt    ntot;
  PetscFunctionBegin;
  PetscCall(PetscLogEventBegin(REEF_Output, 0, 0, 0, 0));
  if (!held_) PetscCall(GetFields());
  PetscCall(PetscSNPrintf(grp, sizeof(grp), "/snapshot_%06" PetscInt_FMT, step_));
  const std::vector<std::string> fields = SnapshotFields(output_fields_, lib_);
  PetscCall(PetscViewerHDF5Open(comm_, output_file_.c_str(), snapshot_list_.empty() ? FILE_MODE_WRITE : FILE_MODE_APPEND, &v));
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
  PetscCall(PetscLogEventEnd(REEF_Output, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

// After a restart: the snapshots of -output_file up to the checkpoint's step
// stay (later ones, from a run that went on past the checkpoint, are unlinked),
// and new snapshots are appended to the same file and XDMF series.
PetscErrorCode Sim::ReadSnapshotList()
{
  std::string packed; // group \t time \t n \t field,field \n ...
  PetscFunctionBegin;
  snapshot_list_.clear();
  if (rank_ == 0) {
    PetscBool exists;
    PetscCall(PetscTestFile(output_file_.c_str(), 'r', &exists));
    if (exists) {
      const hid_t f = H5Fopen(output_file_.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
      PetscCheck(f >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "-restart: cannot open the snapshot file %s (-output_file) to append to it", output_file_.c_str());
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
PetscErrorCode Sim::WriteXdmf()
{
  std::ostringstream s;
  PetscFunctionBegin;
  const std::string h5 = Basename(output_file_);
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
  std::string xmf = output_file_;
  const size_t dot = xmf.rfind(".h5");
  xmf = (dot != std::string::npos ? xmf.substr(0, dot) : xmf) + ".xmf";
  PetscCall(WriteFileAtomic(comm_, xmf, s.str()));
  PetscFunctionReturn(0);
}

// Everything needed to continue bit for bit: the state, the forces of the
// current state (the next step's first half kick uses them), and the
// tangential springs. Written to a temporary file, then renamed.
PetscErrorCode Sim::WriteCheckpoint(const std::string &path)
{
  PetscViewer v;
  PetscFunctionBegin;
  PetscCall(PetscLogEventBegin(REEF_Output, 0, 0, 0, 0));
  if (!held_) PetscCall(GetFields());
  const std::string tmp = path + ".tmp";
  PetscCall(PetscViewerHDF5Open(comm_, tmp.c_str(), FILE_MODE_WRITE, &v));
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
  if (sleep_velocity_ > 0) { // who is asleep, and the forces of the frozen pairs (a restart uses them as the run would)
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
  // The scene it belongs to: a restart compares these (Sim::AllowRestartChanges).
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
  if (rank_ == 0) PetscCheck(std::rename(tmp.c_str(), path.c_str()) == 0, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "Cannot rename checkpoint %s to %s", tmp.c_str(), path.c_str());
  PetscCallMPI(MPI_Barrier(comm_));
  PetscCall(PetscLogEventEnd(REEF_Output, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

PetscErrorCode Sim::ReadCheckpoint(const std::string &path)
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
  PetscCheck(dt == dt_ || restart_allow_.count("dt") || restart_allow_.count("all"), comm_, PETSC_ERR_ARG_WRONG,
             "Checkpoint %s was written with dt %g s, but this run has -dt %g s: an exact restart needs the same dt (-restart_allow dt to change it on purpose)", path.c_str(), dt, dt_);
  PetscCall(CheckScene(path, stored, nstored));
  pending_.clear();
  for (size_t r = 0; r + 22 <= st.size(); r += 22) {
    ParticleRecord p;
    for (int k = 0; k < 3; ++k) p.x[k] = st[r + k], p.v[k] = st[r + 3 + k], p.w[k] = st[r + 6 + k], p.f[k] = st[r + 13 + k], p.t[k] = st[r + 16 + k];
    for (int k = 0; k < 4; ++k) p.q[k] = st[r + 9 + k];
    p.shape = (PetscInt)st[r + 19], p.flags = (PetscInt)st[r + 20], p.gid = (int64_t)st[r + 21];
    if (r / 22 < calm.size()) p.calm = (PetscInt)calm[r / 22];
    PetscCheck(p.shape >= 0 && p.shape < lib_.Size(), comm_, PETSC_ERR_FILE_UNEXPECTED, "Checkpoint %s refers to shape %" PetscInt_FMT ", but this run defines %" PetscInt_FMT " shapes", path.c_str(),
               p.shape, lib_.Size());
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
