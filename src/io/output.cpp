// HDF5 snapshots (PetscViewerHDF5, one file per run, one group per output
// time) with an XDMF sidecar for ParaView, and exact checkpoints.
#include <reef/sim.hpp>

#include <petscviewerhdf5.h>

#include <cstdio>
#include <map>
#include <sstream>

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

std::string Basename(const std::string &p)
{
  const size_t s = p.find_last_of('/');
  return s == std::string::npos ? p : p.substr(s + 1);
}

} // namespace

PetscErrorCode Sim::WriteSnapshot()
{
  PetscViewer v;
  char        grp[64];
  PetscInt    ntot;
  PetscFunctionBegin;
  PetscCall(PetscLogEventBegin(REEF_Output, 0, 0, 0, 0));
  if (!held_) PetscCall(GetFields());
  PetscCall(PetscSNPrintf(grp, sizeof(grp), "/snapshot_%06" PetscInt_FMT, step_));
  PetscCall(PetscViewerHDF5Open(comm_, output_file_.c_str(), snapshot_list_.empty() ? FILE_MODE_WRITE : FILE_MODE_APPEND, &v));
  PetscCall(PetscViewerHDF5PushGroup(v, grp));
  const PetscInt n = n_owned_;
  PetscCall(WriteRows(comm_, v, "position", n, 3, [&](PetscInt i, PetscInt k) { return fl_.x[3 * i + k]; }));
  for (const std::string &f : output_fields_) {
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
  snapshot_list_.push_back({grp, time_, ntot});
  PetscCall(WriteXdmf());
  PetscCall(PetscLogEventEnd(REEF_Output, 0, 0, 0, 0));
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
    for (const std::string &f : output_fields_) {
      const int bs = f == "quaternion" ? 4 : (f == "shape" || f == "gid") ? 1 : 3;
      s << "    <Attribute Name=\"" << f << "\" AttributeType=\"" << (bs == 3 ? "Vector" : bs == 1 ? "Scalar" : "Matrix") << "\" Center=\"Node\"><DataItem Dimensions=\"" << sn.n;
      if (bs > 1) s << " " << bs;
      s << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << h5 << ":" << sn.group << "/" << f << "</DataItem></Attribute>\n";
    }
    s << "   </Grid>\n";
  }
  s << "  </Grid>\n </Domain>\n</Xdmf>\n";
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
  std::vector<std::array<double, 7>> springs;
  for (auto &[key, e] : history_.Map())
    for (auto &s : e.springs) springs.push_back({(double)(int32_t)(key >> 32), (double)(int32_t)(key & 0xffffffffu), (double)e.stamp, (double)s.node, s.s[0], s.s[1], s.s[2]});
  PetscInt nsp = (PetscInt)springs.size(), gsp;
  PetscCallMPI(MPI_Allreduce(&nsp, &gsp, 1, MPIU_INT, MPI_SUM, comm_));
  if (gsp) PetscCall(WriteRows(comm_, v, "history", nsp, 7, [&](PetscInt i, PetscInt k) { return springs[i][k]; }));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/checkpoint", "history_rows", PETSC_INT, &gsp));
  const double next = (double)next_gid_;
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/checkpoint", "time", PETSC_REAL, &time_));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/checkpoint", "step", PETSC_INT, &step_));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/checkpoint", "next_gid", PETSC_REAL, &next));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/checkpoint", "dt", PETSC_REAL, &dt_));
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
  PetscCall(PetscViewerHDF5Open(comm_, path.c_str(), FILE_MODE_READ, &v));
  PetscCall(PetscViewerHDF5PushGroup(v, "/checkpoint"));
  PetscCall(ReadRows(comm_, v, "state", 22, st));
  PetscInt gsp = 0;
  PetscCall(PetscViewerHDF5ReadAttribute(v, "/checkpoint", "history_rows", PETSC_INT, NULL, &gsp));
  if (gsp) PetscCall(ReadRows(comm_, v, "history", 7, hs));
  PetscCall(PetscViewerHDF5ReadAttribute(v, "/checkpoint", "time", PETSC_REAL, NULL, &time_));
  PetscCall(PetscViewerHDF5ReadAttribute(v, "/checkpoint", "step", PETSC_INT, NULL, &step_));
  PetscCall(PetscViewerHDF5ReadAttribute(v, "/checkpoint", "next_gid", PETSC_REAL, NULL, &next));
  PetscCall(PetscViewerHDF5ReadAttribute(v, "/checkpoint", "dt", PETSC_REAL, NULL, &dt));
  PetscCall(PetscViewerHDF5PopGroup(v));
  PetscCall(PetscViewerDestroy(&v));
  PetscCheck(dt == dt_, comm_, PETSC_ERR_ARG_WRONG, "Checkpoint %s was written with dt %g s, but this run has -dt %g s: an exact restart needs the same dt", path.c_str(), dt, dt_);
  pending_.clear();
  for (size_t r = 0; r + 22 <= st.size(); r += 22) {
    ParticleRecord p;
    for (int k = 0; k < 3; ++k) p.x[k] = st[r + k], p.v[k] = st[r + 3 + k], p.w[k] = st[r + 6 + k], p.f[k] = st[r + 13 + k], p.t[k] = st[r + 16 + k];
    for (int k = 0; k < 4; ++k) p.q[k] = st[r + 9 + k];
    p.shape = (PetscInt)st[r + 19], p.flags = (PetscInt)st[r + 20], p.gid = (int64_t)st[r + 21];
    PetscCheck(p.shape >= 0 && p.shape < lib_.Size(), comm_, PETSC_ERR_FILE_UNEXPECTED, "Checkpoint %s refers to shape %" PetscInt_FMT ", but this run defines %" PetscInt_FMT " shapes", path.c_str(),
               p.shape, lib_.Size());
    pending_.push_back(p);
  }
  next_gid_ = (int64_t)next;
  // Every rank takes every spring; neighbour-list building keeps the ones it needs.
  int              nl = (int)hs.size();
  std::vector<int> cnt(size_), dsp(size_ + 1, 0);
  PetscCallMPI(MPI_Allgather(&nl, 1, MPI_INT, cnt.data(), 1, MPI_INT, comm_));
  for (int r = 0; r < size_; ++r) dsp[r + 1] = dsp[r] + cnt[r];
  std::vector<double> all(dsp[size_]);
  PetscCallMPI(MPI_Allgatherv(hs.data(), nl, MPI_DOUBLE, all.data(), cnt.data(), dsp.data(), MPI_DOUBLE, comm_));
  std::map<std::pair<uint64_t, PetscInt>, std::array<double, 4>> springs; // dedupes pairs saved by two ranks
  for (size_t r = 0; r + 7 <= all.size(); r += 7) springs[{ContactHistory::Key((int64_t)all[r], (int64_t)all[r + 1]), (PetscInt)all[r + 3]}] = {all[r + 2], all[r + 4], all[r + 5], all[r + 6]};
  history_.Map().clear();
  for (auto &[k, s] : springs) {
    auto &e = history_.Map()[k.first];
    e.stamp = (PetscInt)s[0];
    e.springs.push_back({k.second, {s[1], s[2], s[3]}});
  }
  restarted_ = true;
  PetscFunctionReturn(0);
}

} // namespace reef
