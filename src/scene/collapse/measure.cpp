// The column collapse's measures: mean speed, mass, the free-surface profile and its
// measures (height, toe, flank fit), the fabric of the major axes, the grains' CSV
// for the pictures, the final contact network and the major axes.
#include "collapseimpl.hpp"

#include <reef/private/rigid.hpp>

#include <petscviewerhdf5.h>
#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace reef {

namespace {

// Rows of doubles (rank 0 holds them all) as one dataset of the current HDF5 group.
PetscErrorCode WriteTable(MPI_Comm comm, PetscViewer v, const char name[], PetscInt bs, const std::vector<double> &rows)
{
  Vec          x;
  PetscScalar *a;
  PetscMPIInt  rank;
  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  const PetscInt n = rank == 0 ? (PetscInt)rows.size() : 0;
  PetscCall(VecCreate(comm, &x));
  PetscCall(VecSetSizes(x, n, PETSC_DETERMINE));
  PetscCall(VecSetBlockSize(x, bs));
  PetscCall(VecSetType(x, VECMPI));
  PetscCall(PetscObjectSetName((PetscObject)x, name));
  PetscCall(VecGetArray(x, &a));
  for (PetscInt i = 0; i < n; ++i) a[i] = rows[i];
  PetscCall(VecRestoreArray(x, &a));
  PetscCall(VecView(x, v));
  PetscCall(VecDestroy(&x));
  PetscFunctionReturn(0);
}

} // namespace

double MeanSpeed(const std::vector<ParticleRecord> &p)
{
  double s = 0;
  for (auto &q : p) s += std::sqrt(q.v[0] * q.v[0] + q.v[1] * q.v[1] + q.v[2] * q.v[2]);
  return p.empty() ? 0 : s / (double)p.size();
}

double Mass(const Sim &sim, const std::vector<ParticleRecord> &p)
{
  double m = 0;
  for (auto &q : p) m += sim.ShapeMaterial(q.shape).density * sim.Shapes()[q.shape].volume;
  return m;
}

// Highest solid surface point in bins of x over the whole depth: exact for spheres,
// from the surface nodes otherwise.
std::vector<double> CollapseProfile(const Sim &sim, const CollapseGrains &sc, const std::vector<ParticleRecord> &parts, double xmax)
{
  const PetscInt      nb = (PetscInt)std::ceil(xmax / sc.bin);
  std::vector<double> h(nb, 0.0);
  for (const ParticleRecord &p : parts) {
    const ShapeTemplate &t = sim.Shapes()[p.shape];
    if (ShapeKindIsotropic(t.kind) || t.nodes.size() == 0) {
      const double r = ShapeKindIsotropic(t.kind) ? t.bounding_radius : 0.5 * t.equivalent_diameter;
      const PetscInt b0 = std::max<PetscInt>(0, (PetscInt)std::floor((p.x[0] - r) / sc.bin)), b1 = std::min<PetscInt>(nb - 1, (PetscInt)std::floor((p.x[0] + r) / sc.bin));
      for (PetscInt b = b0; b <= b1; ++b) {
        const double lo = b * sc.bin, hi = lo + sc.bin, xc = std::min(std::max(p.x[0], lo), hi), e = std::fabs(xc - p.x[0]);
        if (e < r) h[b] = std::max(h[b], p.x[2] + std::sqrt(r * r - e * e));
      }
    } else {
      double R[9];
      QuatToMatrix(p.q, R);
      for (PetscInt i = 0; i < t.nodes.size(); ++i) {
        const double q[3] = {t.nodes.x[i], t.nodes.y[i], t.nodes.z[i]};
        double       w[3];
        MatVec(R, q, w);
        const PetscInt b = (PetscInt)std::floor((w[0] + p.x[0]) / sc.bin);
        if (b >= 0 && b < nb) h[b] = std::max(h[b], w[2] + p.x[2]);
      }
    }
  }
  return h;
}


// Toe: the end of the deposit that runs without a gap from the back wall, a bin being
// covered where h > half a mean diameter. Crest: the highest point. Flank fit: the
// bins between the crest and the toe where 0.15 H_f <= h <= 0.85 H_f (docs/collapse.md).
CollapseMeasures CollapseMeasure(const CollapseGrains &sc, const std::vector<double> &h)
{
  CollapseMeasures m;
  const double hmin = 0.5 * sc.dmean;
  PetscInt     last = -1;
  for (PetscInt b = 0; b < (PetscInt)h.size() && h[b] > hmin; ++b) last = b;
  m.L_f = (last + 1) * sc.bin;
  PetscInt crest = 0;
  for (PetscInt b = 0; b <= last; ++b)
    if (h[b] > m.H_f) m.H_f = h[b], crest = b;
  // The flank starts after the last bin (from the back) at or above 0.85 H_f.
  PetscInt start = crest;
  for (PetscInt b = crest; b <= last; ++b)
    if (h[b] >= 0.85 * m.H_f) start = b;
  m.x_crest = (start + 0.5) * sc.bin;
  double sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  PetscInt n = 0;
  for (PetscInt b = start; b <= last; ++b) {
    if (h[b] < 0.15 * m.H_f || h[b] > 0.85 * m.H_f) continue;
    const double x = (b + 0.5) * sc.bin, y = h[b];
    sx += x, sy += y, sxx += x * x, sxy += x * y, syy += y * y, ++n;
  }
  m.fit_points = n;
  if (n >= 3) {
    const double vx = sxx - sx * sx / n, vy = syy - sy * sy / n, cxy = sxy - sx * sy / n, slope = cxy / vx;
    m.theta = std::atan(-slope) * 180 / M_PI;
    m.r2    = vy > 0 ? cxy * cxy / (vx * vy) : 0;
    m.intercept = (sy - slope * sx) / n;
  } else if (m.L_f > m.x_crest) m.theta = std::atan(m.H_f / (m.L_f - m.x_crest)) * 180 / M_PI, m.r2 = 0; // too few bins for a fit
  return m;
}

// Fabric tensor of the grains' major axes (body axis of the smallest principal moment).
bool CollapseFabric(const Sim &sim, const CollapseGrains &sc, const std::vector<ParticleRecord> &parts, double F[9], std::vector<std::array<double, 3>> *dirs)
{
  PetscInt n = 0;
  for (int k = 0; k < 9; ++k) F[k] = 0;
  for (const ParticleRecord &p : parts) {
    const int a = (int)sc.major[p.shape];
    if (a < 0) continue;
    double R[9], e[3] = {0, 0, 0}, d[3];
    e[a] = 1;
    QuatToMatrix(p.q, R);
    MatVec(R, e, d);
    if (d[2] < 0) d[0] = -d[0], d[1] = -d[1], d[2] = -d[2]; // an axis, not a direction
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) F[3 * i + j] += d[i] * d[j];
    if (dirs) dirs->push_back({d[0], d[1], d[2]});
    ++n;
  }
  if (!n) return false;
  for (int k = 0; k < 9; ++k) F[k] /= n;
  return true;
}

// The contact network at the end: grain pairs (wall contacts counted apart) with both centres, force and normal.
PetscErrorCode WriteContacts(Sim &sim, const std::vector<ParticleRecord> &parts, PetscInt *npairs, PetscInt *nwall)
{
  std::vector<PairReport> pairs;
  PetscViewer             v;
  PetscFunctionBegin;
  PetscCall(sim.Contacts(pairs));
  std::vector<double> gid, xa, xb, f, nn;
  *nwall = 0;
  auto find = [&](int64_t g) -> const ParticleRecord * {
    auto it = std::lower_bound(parts.begin(), parts.end(), g, [](const ParticleRecord &p, int64_t k) { return p.gid < k; });
    return it != parts.end() && it->gid == g ? &*it : nullptr;
  };
  for (const PairReport &p : pairs) {
    if (p.gid_a < 0) { ++*nwall; continue; }
    const ParticleRecord *a = find(p.gid_a), *b = find(p.gid_b);
    if (!a || !b) continue;
    gid.push_back((double)p.gid_a), gid.push_back((double)p.gid_b);
    for (int k = 0; k < 3; ++k) xa.push_back(a->x[k]), xb.push_back(b->x[k]), f.push_back(p.f[k]), nn.push_back(p.n[k]);
  }
  *npairs = (PetscInt)gid.size() / 2;
  PetscCall(PetscViewerHDF5Open(sim.Comm(), sim.OutputFile().c_str(), FILE_MODE_APPEND, &v));
  PetscCall(PetscViewerHDF5PushGroup(v, "/contacts_final"));
  if (*npairs) {
    PetscCall(WriteTable(sim.Comm(), v, "gid", 2, gid));
    PetscCall(WriteTable(sim.Comm(), v, "x_a", 3, xa));
    PetscCall(WriteTable(sim.Comm(), v, "x_b", 3, xb));
    PetscCall(WriteTable(sim.Comm(), v, "force", 3, f));
    PetscCall(WriteTable(sim.Comm(), v, "normal", 3, nn));
  }
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/contacts_final", "pairs", PETSC_INT, npairs));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/contacts_final", "wall_contacts", PETSC_INT, nwall));
  const double t = sim.Time();
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/contacts_final", "time", PETSC_REAL, &t));
  PetscCall(PetscViewerHDF5PopGroup(v));
  PetscCall(PetscViewerDestroy(&v));
  PetscFunctionReturn(0);
}

// The major axes at the gate's opening and at the end (the rows of -collapse_plot's
// PREFIX_fabric.csv, grains in gid order) as /fabric/initial_axes and /fabric/final_axes.
PetscErrorCode WriteFabric(Sim &sim, const CollapseResults &r)
{
  PetscViewer v;
  PetscFunctionBegin;
  auto flat = [](const std::vector<std::array<double, 3>> &d) {
    std::vector<double> a;
    a.reserve(3 * d.size());
    for (auto &e : d) a.insert(a.end(), e.begin(), e.end());
    return a;
  };
  const PetscInt n0 = (PetscInt)r.dirs_initial.size(), n1 = (PetscInt)r.dirs_final.size(); // the same on every rank (gathered grains)
  PetscCall(PetscViewerHDF5Open(sim.Comm(), sim.OutputFile().c_str(), FILE_MODE_APPEND, &v));
  PetscCall(PetscViewerHDF5PushGroup(v, "/fabric"));
  if (n0) PetscCall(WriteTable(sim.Comm(), v, "initial_axes", 3, flat(r.dirs_initial)));
  if (n1) PetscCall(WriteTable(sim.Comm(), v, "final_axes", 3, flat(r.dirs_final)));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/fabric", "initial_grains", PETSC_INT, &n0));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/fabric", "final_grains", PETSC_INT, &n1));
  const double tg = r.gate_time, t = sim.Time();
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/fabric", "initial_time", PETSC_REAL, &tg));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/fabric", "final_time", PETSC_REAL, &t));
  PetscCall(PetscViewerHDF5PopGroup(v));
  PetscCall(PetscViewerDestroy(&v));
  PetscFunctionReturn(0);
}

std::string GrainsCsv(const Sim &sim, const std::vector<ParticleRecord> &parts)
{
  std::ostringstream o;
  o.precision(9);
  o << "gid,x,y,z,r\n";
  for (auto &p : parts) {
    const ShapeTemplate &t = sim.Shapes()[p.shape];
    o << p.gid << "," << p.x[0] << "," << p.x[1] << "," << p.x[2] << "," << (ShapeKindIsotropic(t.kind) ? t.bounding_radius : 0.5 * t.equivalent_diameter) << "\n";
  }
  return o.str();
}

PetscErrorCode ColumnCollapseImpl::Mark(PhaseMark *m)
{
  PetscFunctionBegin;
  m->wall = MPI_Wtime(), m->step = sim.StepIndex();
  PetscCall(CpuSeconds(comm, &m->cpu));
  PetscFunctionReturn(0);
}

PetscErrorCode ColumnCollapseImpl::AddCost(const PhaseMark &m, CollapsePhaseCost *c)
{
  PhaseMark now;
  PetscFunctionBegin;
  PetscCall(Mark(&now));
  double w = now.wall - m.wall, wmax;
  PetscCallMPI(MPI_Allreduce(&w, &wmax, 1, MPI_DOUBLE, MPI_MAX, comm)); // one figure on every rank
  c->wall += wmax, c->cpu += now.cpu - m.cpu, c->steps += now.step - m.step;
  PetscFunctionReturn(0);
}

// CPU time of the whole process (set-up, phases, output), summed over ranks: on a shared
// machine the wall time also counts other people's work.
PetscErrorCode CpuSeconds(MPI_Comm comm, double *all)
{
  struct rusage ru;
  PetscFunctionBegin;
  getrusage(RUSAGE_SELF, &ru);
  const double cpu = ru.ru_utime.tv_sec + 1e-6 * ru.ru_utime.tv_usec + ru.ru_stime.tv_sec + 1e-6 * ru.ru_stime.tv_usec;
  PetscCallMPI(MPI_Allreduce(&cpu, all, 1, MPI_DOUBLE, MPI_SUM, comm));
  PetscFunctionReturn(0);
}

} // namespace reef
