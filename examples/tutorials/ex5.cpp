static char help[] = "Column collapse (paper section 5.3): grains filled into a box pack by pack, relaxed,\n\
trimmed to a column of -collapse_length x -collapse_depth x -collapse_height, then the gate face\n\
x = L_i is removed and the column collapses onto a floor that runs -collapse_runout ahead.\n\
Measurements (profile, runout, repose angle, speed history, fabric, contact network) are\n\
defined in docs/collapse.md.\n\
  -collapse_packing FILE       packing checkpoint: written if absent, reused if present (with other\n\
                               law parameters or a smaller -dt: a calibration case; nothing else)\n\
  -collapse_profile FILE.csv   free-surface profile t,x,h at -collapse_profile_times and the end\n\
  -collapse_plot PREFIX        PNG side views, profiles and the speed history (PREFIX_*.png)\n\
  -collapse_wall_limit S       stop the fill at the first pack boundary after S s of wall time;\n\
                               the next run with the same -collapse_packing continues it exactly\n\
  -summary FILE                JSON: n_particles, initial_height, initial_length, final_height,\n\
                               runout_length, repose_angle, repose_fit_r2, rest_time, steps,\n\
                               wall_seconds, lost, ...\n\
Grains come from -shape_library FILE.h5 when given, else from the one shape of -shape_type.\n\
SIGTERM/SIGINT stop the phase in progress (no packing from an unfinished fill: the next run\n\
continues it from FILE.fill.json, the state at its last pack boundary), write the\n\
summary marked incomplete and exit with 128 + the signal.\n";

#include <reef/private/rigid.hpp>
#include <reef/reef.hpp>

#include <petscviewerhdf5.h>
#include <sys/resource.h>
#include <time.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

using namespace reef;

#ifndef REEF_SOURCE_DIR
  #define REEF_SOURCE_DIR "."
#endif

namespace {

struct AppCtx {
  double   L = 0.1, D = 0.08, H = 0.2; // column to build (m)
  double   box_height = 0, insert_thickness = 0; // fill box height and its insertion layer (0: from H)
  double   runout = 0;                 // floor ahead of the gate (m; 0: 5 L)
  double   relax = 1.0, t_collapse = 5.0;
  double   fill_speed = 0.05, fill_interval = 1.0, fill_min_interval = 0.05;
  PetscInt fill_max_packs = 1000, pack = 0;
  double   wall_limit = -1; // -collapse_wall_limit: the fill stops at the first pack boundary past it (s of wall time; < 0 never)
  double   rest_speed = 0.005, rest_window = 0.1, rest_min_time = 0.2;
  PetscInt sample = 100;    // steps between speed samples
  double   bin = 0;         // profile bin width (m; 0: half the mean equivalent diameter)
  double   times[32];
  PetscInt ntimes = 0;
  char     packing[PETSC_MAX_PATH_LEN] = "", profile[PETSC_MAX_PATH_LEN] = "", plot[PETSC_MAX_PATH_LEN] = "", speed[PETSC_MAX_PATH_LEN] = "";
  PetscBool contacts = PETSC_TRUE;
};

PetscErrorCode ProcessOptions(AppCtx *c)
{
  PetscBool set;
  PetscFunctionBeginUser;
  const double deftimes[] = {0, 0.2, 0.4, 0.6, 1, 2, 5};
  c->ntimes               = 7;
  for (int k = 0; k < 7; ++k) c->times[k] = deftimes[k];
  PetscOptionsBegin(PETSC_COMM_WORLD, NULL, "Column collapse options", "ex5");
  PetscCall(PetscOptionsReal("-collapse_length", "Column length L_i along x (m)", "ex5", c->L, &c->L, NULL));
  PetscCall(PetscOptionsReal("-collapse_depth", "Column depth along y (m)", "ex5", c->D, &c->D, NULL));
  PetscCall(PetscOptionsReal("-collapse_height", "Column height H_i after the trim (m)", "ex5", c->H, &c->H, NULL));
  PetscCall(PetscOptionsReal("-collapse_box_height", "Height of the fill box (m; 0: 1.5 H_i)", "ex5", c->box_height, &c->box_height, NULL));
  PetscCall(PetscOptionsReal("-collapse_insert_thickness", "Thickness of the insertion layer at the top of the box (m; 0: a quarter of H_i)", "ex5", c->insert_thickness, &c->insert_thickness, NULL));
  PetscCall(PetscOptionsReal("-collapse_runout", "Floor ahead of the gate (m; 0: 5 L_i)", "ex5", c->runout, &c->runout, NULL));
  PetscCall(PetscOptionsReal("-collapse_relax", "Relaxation after the fill (s)", "ex5", c->relax, &c->relax, NULL));
  PetscCall(PetscOptionsReal("-collapse_time", "Longest collapse after the gate opens (s)", "ex5", c->t_collapse, &c->t_collapse, NULL));
  PetscCall(PetscOptionsReal("-collapse_rest_speed", "Mean grain speed under which the collapse is at rest (m/s)", "ex5", c->rest_speed, &c->rest_speed, NULL));
  PetscCall(PetscOptionsReal("-collapse_rest_window", "Time the mean speed must stay under -collapse_rest_speed (s)", "ex5", c->rest_window, &c->rest_window, NULL));
  PetscCall(PetscOptionsReal("-collapse_rest_min_time", "No rest is declared before this time after the gate opens (s)", "ex5", c->rest_min_time, &c->rest_min_time, NULL));
  PetscCall(PetscOptionsInt("-collapse_pack", "Grains per inserted pack (0: bounding spheres filling a quarter of the insertion layer)", "ex5", c->pack, &c->pack, NULL));
  PetscCall(PetscOptionsReal("-collapse_fill_speed", "Mean speed under which a pack has settled and the next is inserted (m/s)", "ex5", c->fill_speed, &c->fill_speed, NULL));
  PetscCall(PetscOptionsReal("-collapse_fill_interval", "Longest time between two packs (s)", "ex5", c->fill_interval, &c->fill_interval, NULL));
  PetscCall(PetscOptionsReal("-collapse_fill_min_interval", "Shortest time between two packs (s)", "ex5", c->fill_min_interval, &c->fill_min_interval, NULL));
  PetscCall(PetscOptionsInt("-collapse_fill_max_packs", "Packs inserted at most before the fill is declared a failure", "ex5", c->fill_max_packs, &c->fill_max_packs, NULL));
  PetscCall(PetscOptionsReal("-collapse_wall_limit", "Stop the fill at the first pack boundary after this many seconds of wall time, to continue on the next run from FILE.fill.json (needs -collapse_packing; < 0: never)", "ex5", c->wall_limit, &c->wall_limit, NULL));
  PetscCall(PetscOptionsInt("-collapse_sample_interval", "Steps between two samples of the mean speed", "ex5", c->sample, &c->sample, NULL));
  PetscCall(PetscOptionsReal("-collapse_profile_bin", "Width of the profile bins along x (m; 0: half the mean equivalent diameter)", "ex5", c->bin, &c->bin, NULL));
  {
    double   t[32];
    PetscInt nt = 32;
    for (PetscInt k = 0; k < 32; ++k) t[k] = k < c->ntimes ? c->times[k] : 0; // -help shows the defaults
    PetscCall(PetscOptionsRealArray("-collapse_profile_times", "Profile times after the gate opens (s)", "ex5", t, &nt, &set));
    if (set) {
      c->ntimes = nt;
      for (PetscInt k = 0; k < nt; ++k) c->times[k] = t[k];
    }
  }
  PetscCall(PetscOptionsString("-collapse_packing", "Packing checkpoint (written if absent, reused if present)", "ex5", c->packing, c->packing, sizeof(c->packing), NULL));
  PetscCall(PetscOptionsString("-collapse_profile", "CSV of the profile t,x,h", "ex5", c->profile, c->profile, sizeof(c->profile), NULL));
  PetscCall(PetscOptionsString("-collapse_plot", "Prefix of the PNG pictures", "ex5", c->plot, c->plot, sizeof(c->plot), NULL));
  PetscCall(PetscOptionsString("-collapse_speed", "CSV of the mean speed history t,phase,speed", "ex5", c->speed, c->speed, sizeof(c->speed), NULL));
  PetscCall(PetscOptionsBool("-collapse_contacts", "Write the final contact network into the HDF5 output (-output_file)", "ex5", c->contacts, &c->contacts, NULL));
  PetscOptionsEnd();
  auto positive = [](double v) { return v > 0 && std::isfinite(v); };
  PetscCheck(positive(c->L), PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-collapse_length must be a positive length in m, got %g", c->L);
  PetscCheck(positive(c->D), PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-collapse_depth must be a positive length in m, got %g", c->D);
  PetscCheck(positive(c->H), PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-collapse_height must be a positive length in m, got %g", c->H);
  if (c->box_height == 0) c->box_height = 1.5 * c->H;
  if (c->insert_thickness == 0) c->insert_thickness = 0.25 * c->H;
  if (c->runout == 0) c->runout = 5 * c->L;
  PetscCheck(positive(c->box_height), PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-collapse_box_height must be positive (m), got %g", c->box_height);
  PetscCheck(positive(c->insert_thickness) && c->insert_thickness < c->box_height, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE,
             "-collapse_insert_thickness must be positive and below -collapse_box_height %g m, got %g", c->box_height, c->insert_thickness);
  PetscCheck(positive(c->runout), PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-collapse_runout must be a positive length in m, got %g", c->runout);
  PetscCheck(c->relax >= 0 && std::isfinite(c->relax), PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-collapse_relax must be >= 0 s, got %g", c->relax);
  PetscCheck(positive(c->t_collapse), PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-collapse_time must be positive (s), got %g", c->t_collapse);
  PetscCheck(c->rest_speed >= 0 && std::isfinite(c->rest_speed), PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-collapse_rest_speed must be >= 0 m/s, got %g", c->rest_speed);
  PetscCheck(c->rest_window >= 0 && std::isfinite(c->rest_window), PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-collapse_rest_window must be >= 0 s, got %g", c->rest_window);
  PetscCheck(positive(c->fill_speed), PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-collapse_fill_speed must be positive (m/s), got %g", c->fill_speed);
  PetscCheck(positive(c->fill_interval) && c->fill_min_interval >= 0 && c->fill_min_interval <= c->fill_interval, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE,
             "-collapse_fill_interval (%g s) must be positive and at least -collapse_fill_min_interval (%g s)", c->fill_interval, c->fill_min_interval);
  PetscCheck(c->fill_max_packs > 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-collapse_fill_max_packs must be positive, got %" PetscInt_FMT, c->fill_max_packs);
  PetscCheck(c->pack >= 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-collapse_pack must be >= 0, got %" PetscInt_FMT, c->pack);
  PetscCheck(c->sample > 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-collapse_sample_interval must be positive, got %" PetscInt_FMT, c->sample);
  PetscCheck(c->bin >= 0 && std::isfinite(c->bin), PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-collapse_profile_bin must be >= 0 m, got %g", c->bin);
  for (PetscInt k = 0; k < c->ntimes; ++k)
    PetscCheck(c->times[k] >= 0 && std::isfinite(c->times[k]) && (k == 0 || c->times[k] > c->times[k - 1]), PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE,
               "-collapse_profile_times must be increasing times >= 0 s; entry %" PetscInt_FMT " is %g", k, c->times[k]);
  PetscFunctionReturn(0);
}

// Everything measured is computed from the gathered particles (sorted by gid), so
// it does not depend on the number of ranks.
struct Scene {
  const AppCtx *c;
  double        dmean = 0, rmax = 0, bin = 0;
  std::vector<double> major; // per template: body axis of the smallest principal moment (-1: none)
};

// Rank 0's string on every rank.
PetscErrorCode BroadcastString(MPI_Comm comm, std::string *s)
{
  long long n = (long long)s->size();
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Bcast(&n, 1, MPI_LONG_LONG, 0, comm));
  s->resize((size_t)n);
  if (n > 0) PetscCallMPI(MPI_Bcast(&(*s)[0], (int)n, MPI_CHAR, 0, comm));
  PetscFunctionReturn(0);
}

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
std::vector<double> Profile(const Sim &sim, const Scene &sc, const std::vector<ParticleRecord> &parts, double xmax)
{
  const PetscInt      nb = (PetscInt)std::ceil(xmax / sc.bin);
  std::vector<double> h(nb, 0.0);
  for (const ParticleRecord &p : parts) {
    const ShapeTemplate &t = sim.Shapes()[p.shape];
    if (t.kind == ShapeKind::Sphere || t.nodes.size() == 0) {
      const double r = t.kind == ShapeKind::Sphere ? t.bounding_radius : 0.5 * t.equivalent_diameter;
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

struct Measures {
  double H_f = 0, L_f = 0, theta = 0, r2 = 0, x_crest = 0, intercept = 0; // fit h = intercept - tan(theta) x
  PetscInt fit_points = 0;
};

// Toe: the end of the deposit that runs without a gap from the back wall, a bin being
// covered where h > half a mean diameter. Crest: the highest point. Flank fit: the
// bins between the crest and the toe where 0.15 H_f <= h <= 0.85 H_f (docs/collapse.md).
Measures Measure(const Scene &sc, const std::vector<double> &h)
{
  Measures m;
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
bool Fabric(const Sim &sim, const Scene &sc, const std::vector<ParticleRecord> &parts, double F[9], std::vector<std::array<double, 3>> *dirs)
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

// Reads the scene attributes of a packing file, or checks them against this scene.
struct PackingScene {
  double L, D, H, rho, dt, vol, rmax;
  PetscInt nshapes;
  std::string law; // contact law type
};

PetscErrorCode PackingSceneOf(Sim &sim, const AppCtx &c, PackingScene *s)
{
  PetscFunctionBeginUser;
  s->L = c.L, s->D = c.D, s->H = c.H, s->rho = sim.Mat().density, s->dt = sim.Dt(), s->nshapes = sim.Shapes().Size(), s->vol = 0, s->rmax = sim.Shapes().MaxBoundingRadius();
  s->law = sim.Law().Type();
  for (PetscInt i = 0; i < sim.Shapes().Size(); ++i) s->vol += sim.Shapes()[i].volume * sim.Shapes().Weight(i);
  PetscFunctionReturn(0);
}

const char *PackingKeys[] = {"collapse_length", "collapse_depth", "collapse_height", "material_density", "dt", "mean_template_volume", "max_bounding_radius"};

PetscErrorCode PackingWriteScene(MPI_Comm comm, const std::string &path, const PackingScene &s)
{
  PetscViewer v;
  PetscFunctionBeginUser;
  const double vals[] = {s.L, s.D, s.H, s.rho, s.dt, s.vol, s.rmax};
  PetscCall(PetscViewerHDF5Open(comm, path.c_str(), FILE_MODE_APPEND, &v));
  for (int k = 0; k < 7; ++k) PetscCall(PetscViewerHDF5WriteAttribute(v, "/checkpoint", PackingKeys[k], PETSC_REAL, &vals[k]));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/checkpoint", "shape_count", PETSC_INT, &s.nshapes));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/checkpoint", "contact_type", PETSC_STRING, s.law.c_str()));
  PetscCall(PetscViewerDestroy(&v));
  PetscFunctionReturn(0);
}

// What a calibration case may change (docs/collapse.md "Calibration"): the contact law's
// parameters, and dt to a smaller value (a stiffer case); *dt_packing gets the packing's dt.
// Everything else is the packing's scene and must match.
PetscErrorCode PackingCheckScene(MPI_Comm comm, const std::string &path, const PackingScene &s, double *time, double *dt_packing)
{
  PetscViewer v;
  PetscBool   has;
  PetscFunctionBeginUser;
  const double here[] = {s.L, s.D, s.H, s.rho, s.dt, s.vol, s.rmax};
  PetscCall(PetscViewerHDF5Open(comm, path.c_str(), FILE_MODE_READ, &v));
  PetscCall(PetscViewerHDF5HasAttribute(v, "/checkpoint", PackingKeys[0], &has));
  if (!has) {
    PetscCall(PetscViewerDestroy(&v));
    SETERRQ(comm, PETSC_ERR_FILE_UNEXPECTED, "-collapse_packing %s is not a column-collapse packing (no scene attributes in /checkpoint): give another file name, or delete it to fill anew",
            path.c_str());
  }
  for (int k = 0; k < 7; ++k) {
    double there;
    PetscCall(PetscViewerHDF5ReadAttribute(v, "/checkpoint", PackingKeys[k], PETSC_REAL, NULL, &there));
    if (k == 4) { // dt: a smaller step is a deliberate change (a stiffer law needs it), a larger one is refused
      *dt_packing = there;
      if (here[k] <= there * (1 + 1e-12)) continue;
      PetscCall(PetscViewerDestroy(&v));
      SETERRQ(comm, PETSC_ERR_FILE_UNEXPECTED,
              "-collapse_packing %s was settled at dt %.10g s; this run asks for -dt %.10g s. A packing is reused at its own dt or a smaller one (a stiffer case, e.g. Table 2 case 6), "
              "never a larger one, which its stiffest contacts (faces are stiffer than -contact_kn) may not survive: give -dt <= %.10g, or another file name to fill anew",
              path.c_str(), there, here[k], there);
    }
    if (!(std::fabs(there - here[k]) <= 1e-12 * std::max(std::fabs(there), std::fabs(here[k])))) {
      PetscCall(PetscViewerDestroy(&v));
      SETERRQ(comm, PETSC_ERR_FILE_UNEXPECTED,
              "-collapse_packing %s was made for another scene: its %s is %.10g, this run's is %.10g. Use the options it was made with, another file name, or delete it to fill anew",
              path.c_str(), PackingKeys[k], there, here[k]);
    }
  }
  PetscInt n;
  PetscCall(PetscViewerHDF5ReadAttribute(v, "/checkpoint", "shape_count", PETSC_INT, NULL, &n));
  PetscCall(PetscViewerHDF5ReadAttribute(v, "/checkpoint", "time", PETSC_REAL, NULL, time));
  std::string law = "(not recorded)";
  PetscCall(PetscViewerHDF5HasAttribute(v, "/checkpoint", "contact_type", &has));
  if (has) {
    char *t = NULL;
    PetscCall(PetscViewerHDF5ReadAttribute(v, "/checkpoint", "contact_type", PETSC_STRING, NULL, &t));
    law = t;
    PetscCall(PetscFree(t));
  }
  PetscCall(PetscViewerDestroy(&v));
  PetscCheck(n == s.nshapes, comm, PETSC_ERR_FILE_UNEXPECTED, "-collapse_packing %s was made with %" PetscInt_FMT " grain templates, this run has %" PetscInt_FMT ": use the same -shape_* / -shape_library, or delete it",
             path.c_str(), n, s.nshapes);
  // Another law's parameters are a calibration case; another law is another model, whose overlaps the packing does not hold.
  PetscCheck(law == s.law, comm, PETSC_ERR_FILE_UNEXPECTED,
             "-collapse_packing %s was made for another scene: it was settled under -contact_type %s, this run uses %s. A calibration case may change the law's parameters, not the law: "
             "use -contact_type %s, another file name, or delete it to fill anew",
             path.c_str(), law.c_str(), s.law.c_str(), law.c_str());
  PetscFunctionReturn(0);
}

// Rows of doubles (rank 0 holds them all) as one dataset of the current HDF5 group.
PetscErrorCode WriteTable(MPI_Comm comm, PetscViewer v, const char name[], PetscInt bs, const std::vector<double> &rows)
{
  Vec          x;
  PetscScalar *a;
  PetscMPIInt  rank;
  PetscFunctionBeginUser;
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

// The contact network at the end: grain pairs (wall contacts counted apart) with both centres, force and normal.
PetscErrorCode WriteContacts(Sim &sim, const std::vector<ParticleRecord> &parts, PetscInt *npairs, PetscInt *nwall)
{
  std::vector<PairReport> pairs;
  PetscViewer             v;
  PetscFunctionBeginUser;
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

std::string GrainsCsv(const Sim &sim, const std::vector<ParticleRecord> &parts)
{
  std::ostringstream o;
  o.precision(9);
  o << "gid,x,y,z,r\n";
  for (auto &p : parts) {
    const ShapeTemplate &t = sim.Shapes()[p.shape];
    o << p.gid << "," << p.x[0] << "," << p.x[1] << "," << p.x[2] << "," << (t.kind == ShapeKind::Sphere ? t.bounding_radius : 0.5 * t.equivalent_diameter) << "\n";
  }
  return o.str();
}

// SIGTERM/SIGINT between two Run() calls (Sim::Run catches them during a run and
// puts this handler back after it): remembered as Sim::Run does, so the phase that
// comes next stops instead of the process dying mid-write; a second signal kills.
// The same signal again within a second is one request delivered twice (timeout(1)
// signals the child and then its process group), not a second one.
volatile sig_atomic_t first_signal = 0;
struct timespec       first_signal_time;

void OnSignal(int sig)
{
  struct timespec now;
  clock_gettime(CLOCK_MONOTONIC, &now); // async-signal-safe
  if (InterruptSignal()) {
    if (first_signal == sig && now.tv_sec - first_signal_time.tv_sec < 1) return;
    std::signal(sig, SIG_DFL);
    std::raise(sig);
    return;
  }
  first_signal = sig, first_signal_time = now;
  SetInterruptSignal(sig);
}

PetscErrorCode CatchSignals()
{
  struct sigaction sa;
  PetscFunctionBeginUser;
  std::memset(&sa, 0, sizeof(sa));
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  PetscCheck(sigaction(SIGTERM, &sa, nullptr) == 0 && sigaction(SIGINT, &sa, nullptr) == 0, PETSC_COMM_SELF, PETSC_ERR_SYS, "Cannot install the SIGTERM/SIGINT handler");
  PetscFunctionReturn(0);
}

// Whether any rank has had a signal (collective, so that every rank stops at the same place).
PetscErrorCode Signalled(MPI_Comm comm, bool *any)
{
  int sig = InterruptSignal(), gsig;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Allreduce(&sig, &gsig, 1, MPI_INT, MPI_MAX, comm));
  if (gsig) SetInterruptSignal(gsig);
  *any = gsig != 0;
  PetscFunctionReturn(0);
}

// CPU time of the whole process (set-up, phases, output), summed over ranks: on a shared
// machine the wall time also counts other people's work.
PetscErrorCode CpuSeconds(MPI_Comm comm, double *all)
{
  struct rusage ru;
  PetscFunctionBeginUser;
  getrusage(RUSAGE_SELF, &ru);
  const double cpu = ru.ru_utime.tv_sec + 1e-6 * ru.ru_utime.tv_usec + ru.ru_stime.tv_sec + 1e-6 * ru.ru_stime.tv_usec;
  PetscCallMPI(MPI_Allreduce(&cpu, all, 1, MPI_DOUBLE, MPI_SUM, comm));
  PetscFunctionReturn(0);
}

// A path stored in FILE.fill.json is relative to that file's folder (the fill moves with its files).
std::string BesideFile(const std::string &file, const std::string &path)
{
  if (path.empty() || path[0] == '/') return path;
  const size_t s = file.find_last_of('/');
  return s == std::string::npos ? path : file.substr(0, s + 1) + path;
}

std::string FileName(const std::string &path)
{
  const size_t s = path.find_last_of('/');
  return s == std::string::npos ? path : path.substr(s + 1);
}

// The options a fill goes by: a fill continues with its own, or the packing mixes two fills.
json FillOptions(const AppCtx &c, const Generator &gen)
{
  json o;
  o["-collapse_pack"]              = gen.Count(); // grains per pack, as the fill inserts them
  o["-collapse_fill_speed"]        = c.fill_speed;
  o["-collapse_fill_interval"]     = c.fill_interval;
  o["-collapse_fill_min_interval"] = c.fill_min_interval;
  o["-collapse_sample_interval"]   = c.sample;
  o["-collapse_box_height"]        = c.box_height;
  o["-collapse_insert_thickness"]  = c.insert_thickness;
  o["-generator_seed"]             = gen.Seed();
  return o;
}

// Refuses to continue a fill under other fill options than those it was started with.
PetscErrorCode CheckFillOptions(MPI_Comm comm, const std::string &fill_json, const json &stored, const json &now)
{
  PetscFunctionBeginUser;
  for (auto it = now.begin(); it != now.end(); ++it) {
    if (!stored.contains(it.key())) continue;
    const double a = stored[it.key()].get<double>(), b = it.value().get<double>();
    PetscCheck(std::fabs(a - b) <= 1e-12 * std::max(std::fabs(a), std::fabs(b)), comm, PETSC_ERR_ARG_INCOMP,
               "The fill in progress (%s) was started with %s %.10g; this run gives %.10g. A fill continues with its own options, else the packing mixes two fills: give %s %.10g, "
               "or delete %s to fill anew",
               fill_json.c_str(), it.key().c_str(), a, b, it.key().c_str(), a, fill_json.c_str());
  }
  PetscFunctionReturn(0);
}

PetscErrorCode Run(AppCtx *c)
{
  MPI_Comm    comm = PETSC_COMM_WORLD;
  PetscMPIInt rank, size;
  Scene       sc;
  PetscFunctionBeginUser;
  sc.c = c;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCallMPI(MPI_Comm_size(comm, &size));

  // The scene in code: a box with its gate face x = L_i, an open top, side walls
  // and floor that run on ahead of the gate; the domain ends where the floor does.
  Sim sim(comm);
  {
    auto plane = [](const char *name, double px, double py, double pz, double nx, double ny, double nz) {
      WallPlane w;
      w.name = name, w.p0[0] = px, w.p0[1] = py, w.p0[2] = pz, w.n[0] = nx, w.n[1] = ny, w.n[2] = nz;
      return w;
    };
    std::vector<WallPlane> planes = {plane("xmin", 0, 0, 0, 1, 0, 0), plane("xmax", c->L, 0, 0, -1, 0, 0), plane("ymin", 0, 0, 0, 0, 1, 0), plane("ymax", 0, c->D, 0, 0, -1, 0),
                                     plane("zmin", 0, 0, 0, 0, 0, 1)};
    std::unique_ptr<Wall> box;
    PetscCall(WallCreateFromPlanes(comm, "collapse box", planes, &box));
    sim.AddWall(std::move(box));
    const double m = 0.05 * std::max(c->L, c->H), lo[3] = {-m, -m, -m}, hi[3] = {c->L + c->runout, c->D + m, c->box_height + m};
    sim.SetDomain(lo, hi);
    sim.SetRemoveOutside(true); // grains that run off the floor's end are lost, and counted
    sim.SetDefaultTimeStep(1e-5);
    sim.SetRecordContacts(true);
  }
  PetscCall(sim.SetFromOptions());
  PetscCall(sim.AddShapesFromOptions(NULL));
  const ShapeLibrary &lib = sim.Shapes();
  sc.rmax                 = lib.MaxBoundingRadius();
  {
    double wsum = 0;
    for (PetscInt i = 0; i < lib.Size(); ++i) sc.dmean += lib.Weight(i) * lib[i].equivalent_diameter, wsum += lib.Weight(i);
    sc.dmean /= wsum;
    sc.bin = c->bin > 0 ? c->bin : 0.5 * sc.dmean;
    for (PetscInt i = 0; i < lib.Size(); ++i) {
      const Eigen::Vector3d &I = lib[i].inertia;
      PetscInt               a = 0;
      for (int k = 1; k < 3; ++k)
        if (I[k] < I[a]) a = k;
      const bool distinct = lib[i].kind != ShapeKind::Sphere && (I.maxCoeff() - I.minCoeff()) > 1e-6 * I.maxCoeff();
      sc.major.push_back(distinct ? (double)a : -1.0);
    }
  }
  // Checks before any long phase.
  PetscCheck(2 * sc.rmax < std::min(c->L, c->D), comm, PETSC_ERR_ARG_OUTOFRANGE,
             "The box is too small for one grain: -collapse_length %g m and -collapse_depth %g m must both exceed the largest grain's bounding diameter %g m", c->L, c->D, 2 * sc.rmax);
  PetscCheck(c->H > 2 * sc.rmax, comm, PETSC_ERR_ARG_OUTOFRANGE, "-collapse_height %g m is less than one grain (bounding diameter %g m)", c->H, 2 * sc.rmax);
  PetscCheck(c->H + 2 * sc.rmax <= c->box_height - c->insert_thickness, comm, PETSC_ERR_ARG_OUTOFRANGE,
             "The fill cannot reach -collapse_height %g m: grains are inserted in the top %g m (-collapse_insert_thickness) of a box %g m high (-collapse_box_height), so the column must "
             "stay below %g m, a grain diameter (%g m) under that layer. Raise -collapse_box_height or lower -collapse_height",
             c->H, c->insert_thickness, c->box_height, c->box_height - c->insert_thickness - 2 * sc.rmax, 2 * sc.rmax);
  PetscCheck(c->insert_thickness > 2 * sc.rmax, comm, PETSC_ERR_ARG_OUTOFRANGE, "-collapse_insert_thickness %g m is thinner than one grain (bounding diameter %g m)", c->insert_thickness,
             2 * sc.rmax);
  PetscCheck(c->runout > 2 * sc.rmax, comm, PETSC_ERR_ARG_OUTOFRANGE, "-collapse_runout %g m is shorter than one grain (bounding diameter %g m)", c->runout, 2 * sc.rmax);

  PetscBool    reuse = PETSC_FALSE;
  PackingScene ps;
  double       t_packing = 0, dt_packing = 0;
  if (c->packing[0]) {
    PetscCall(PetscTestFile(c->packing, 'r', &reuse));
    if (reuse) {
      // dt is final only at SetUp (a default fraction of the critical step); the given one is compared here.
      PetscCall(PackingSceneOf(sim, *c, &ps));
      PetscCall(PackingCheckScene(comm, c->packing, ps, &t_packing, &dt_packing));
      sim.SetRestartFile(c->packing);
      // The checkpoint's own scene check then passes exactly the calibration changes: the
      // law's parameters (its type was checked above) and a smaller dt. Shapes, particles,
      // material, walls, gravity, domain and integrator must still match the packing
      // (-restart_allow adds to this on purpose).
      PetscCall(sim.AllowRestartChanges("law"));
      if (ps.dt < dt_packing) PetscCall(sim.AllowRestartChanges("dt"));
    }
  }
  std::vector<std::array<double, 3>> history; // t, phase (0 fill, 1 relax, 2 collapse), mean speed
  std::vector<ParticleRecord>        parts;
  double                             wall = 0, t0_fill = 0;
  PetscInt                           packs = 0, trimmed = 0, n_fill = 0;
  // A fill in progress: at every pack boundary the state goes to FILE.fill-N.h5 and
  // FILE.fill.json names it (written last, so it names only a complete checkpoint). A
  // run that finds it continues the fill there, with the generator's own random
  // numbers, so the packing is the one an uninterrupted fill makes.
  const std::string fill_json = c->packing[0] ? std::string(c->packing) + ".fill.json" : "";
  json              fill_state;
  PetscBool         resume = PETSC_FALSE;
  if (!reuse && !fill_json.empty()) {
    PetscCall(PetscTestFile(fill_json.c_str(), 'r', &resume));
    if (resume) {
      std::string text;
      if (rank == 0) {
        std::ifstream in(fill_json);
        text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
      }
      PetscCall(BroadcastString(comm, &text));
      try {
        fill_state = json::parse(text);
      } catch (const std::exception &e) {
        SETERRQ(comm, PETSC_ERR_FILE_UNEXPECTED, "%s is not a fill state (%s): delete it to fill anew", fill_json.c_str(), e.what());
      }
      PetscCheck(fill_state.contains("checkpoint") && fill_state.contains("packs") && fill_state.contains("generator"), comm, PETSC_ERR_FILE_UNEXPECTED,
                 "%s lacks checkpoint, packs or generator: delete it to fill anew", fill_json.c_str());
      PetscCheck(fill_state["checkpoint"].is_string(), comm, PETSC_ERR_FILE_UNEXPECTED, "%s: \"checkpoint\" is not a file name: delete it to fill anew", fill_json.c_str());
      const std::string ck = BesideFile(fill_json, fill_state["checkpoint"].get<std::string>());
      PetscBool         there;
      PetscCall(PetscTestFile(ck.c_str(), 'r', &there));
      PetscCheck(there, comm, PETSC_ERR_FILE_OPEN,
                 "%s continues the fill from the state %s, which is not there (moved or deleted?): put it back beside %s, or delete %s to fill anew", fill_json.c_str(), ck.c_str(),
                 fill_json.c_str(), fill_json.c_str());
      PetscCall(PackingSceneOf(sim, *c, &ps));
      PetscCall(PackingCheckScene(comm, ck.c_str(), ps, &t_packing, &dt_packing)); // the same column, law type and dt
      sim.SetRestartFile(ck);
    }
  }
  auto sample = [&](Sim &s, int phase) -> PetscErrorCode {
    PetscFunctionBeginUser;
    std::vector<ParticleRecord> p;
    PetscCall(s.Gather(p));
    history.push_back({s.Time(), (double)phase, MeanSpeed(p)});
    PetscFunctionReturn(0);
  };

  // SIGTERM/SIGINT end a Run() after its step (Sim::Run): the phase stops there, no
  // packing is written from an unfinished fill or relax, the summary is marked
  // incomplete, and ReefFinalize exits with 128 + the signal.
  bool packing_ready = reuse; // a packing file of this scene exists (reused, or written by this run)
  auto stopped = [&](const char *phase) -> PetscErrorCode {
    PetscFunctionBeginUser;
    PetscCall(sim.Gather(parts));
    PetscCall(PetscPrintf(comm, "%s: stopped by signal %d at t = %.4f s (step %" PetscInt_FMT "), %zu grains; %s, the summary is incomplete\n", phase, InterruptSignal(), sim.Time(),
                          sim.StepIndex(), parts.size(),
                          packing_ready ? "the packing is complete, the collapse did not run"
                          : !fill_json.empty() && packs > 1 ? ("no packing written (the next run continues the fill from " + fill_json + ", its last pack boundary)").c_str()
                                                            : "no packing written"));
    json j;
    j["interrupted_phase"] = phase;
    j["n_particles"]       = (PetscInt)parts.size();
    j["steps"]             = sim.StepIndex();
    j["time"]              = sim.Time();
    j["wall_seconds"]      = wall;
    j["fill_packs"]        = packs;
    j["packing_reused"]    = (bool)reuse;
    double cpu;
    PetscCall(CpuSeconds(comm, &cpu));
    j["cpu_seconds"] = cpu;
    PetscCall(SummaryWrite(comm, j));
    PetscFunctionReturn(0);
  };

  bool signalled = false;
  PetscCall(CatchSignals());
  sim.SetFinalTime(t_packing); // each phase sets its own end below
  PetscCall(sim.SetUp());
  if (!reuse) {
    // Fill: packs inserted into the top layer of the box, each settling before the next,
    // until the free surface is above H_i everywhere.
    std::unique_ptr<Generator> gen;
    PetscCall(GeneratorCreateType(comm, NULL, GENERATOR_INSERT, &gen));
    const double glo[3] = {0, 0, c->box_height - c->insert_thickness}, ghi[3] = {c->L, c->D, c->box_height};
    gen->SetRegion(glo, ghi);
    double vmean = 0;
    for (PetscInt i = 0; i < lib.Size(); ++i) vmean += lib.Weight(i) * 4.0 / 3.0 * M_PI * std::pow(lib[i].bounding_radius, 3);
    {
      double wsum = 0;
      for (PetscInt i = 0; i < lib.Size(); ++i) wsum += lib.Weight(i);
      vmean /= wsum;
    }
    // Default pack: bounding spheres filling a quarter of the insertion layer.
    gen->SetCount(c->pack > 0 ? c->pack : std::max<PetscInt>(1, (PetscInt)(0.25 * c->L * c->D * c->insert_thickness / vmean)));
    PetscCall(GeneratorSetFromOptions(*gen));
    if (resume) PetscCall(CheckFillOptions(comm, fill_json, fill_state.value("options", json::object()), FillOptions(*c, *gen))); // before any pack
    PetscCall(PetscPrintf(comm, "fill: packs of up to %" PetscInt_FMT " grains into [0, %g] x [0, %g] x [%g, %g] m until the surface passes H_i = %g m\n", gen->Count(), c->L, c->D, glo[2],
                          ghi[2], c->H));
    t0_fill = sim.Time();
    if (resume) {
      PetscCall(gen->SetState(fill_state["generator"].get<std::string>()));
      packs   = fill_state["packs"].get<PetscInt>();
      wall    = fill_state.value("wall_seconds", 0.0);
      t0_fill = fill_state.value("t0_fill", 0.0);
      for (auto &h : fill_state.value("history", json::array())) history.push_back({h[0].get<double>(), h[1].get<double>(), h[2].get<double>()});
      PetscCall(sim.Gather(parts));
      PetscCall(PetscPrintf(comm, "fill: continuing from %s after pack %" PetscInt_FMT " (%zu grains, t %.4f s)\n", BesideFile(fill_json, fill_state["checkpoint"].get<std::string>()).c_str(), packs,
                            parts.size(), sim.Time()));
    }
    // What a signal in the fill or the relax leaves for the next run (Sim::Run says it).
    auto fill_note = [&](bool saved) {
      sim.SetResumeNote(fill_json.empty() ? "no -collapse_packing given, nothing to continue from"
                        : saved           ? "the next run with -collapse_packing " + std::string(c->packing) + " continues the fill from " + fill_json + " (its last pack boundary)"
                                          : "no pack boundary saved yet: the next run with -collapse_packing " + std::string(c->packing) + " fills anew");
    };
    fill_note(resume);
    // The fill state at a pack boundary (rank 0 writes the JSON; every rank the checkpoint).
    auto save_fill = [&]() -> PetscErrorCode {
      PetscFunctionBeginUser;
      const std::string ck = std::string(c->packing) + ".fill-" + std::to_string((long long)packs) + ".h5";
      PetscCall(sim.WriteCheckpoint(ck));
      PetscCall(PackingSceneOf(sim, *c, &ps));
      PetscCall(PackingWriteScene(comm, ck, ps));
      json j, h = json::array();
      for (auto &x : history) h.push_back({x[0], x[1], x[2]});
      j["checkpoint"] = FileName(ck), j["packs"] = packs, j["generator"] = gen->State(), j["wall_seconds"] = wall, j["t0_fill"] = t0_fill, j["history"] = h; // beside the JSON
      j["options"] = FillOptions(*c, *gen);
      j["n_particles"] = (PetscInt)parts.size(), j["time"] = sim.Time(), j["step"] = sim.StepIndex();
      PetscCall(WriteFileAtomic(comm, fill_json, j.dump(1) + "\n"));
      fill_note(true);
      if (rank == 0 && packs > 1) std::remove((std::string(c->packing) + ".fill-" + std::to_string((long long)(packs - 1)) + ".h5").c_str()); // the one before
      PetscFunctionReturn(0);
    };
    const double wall0 = MPI_Wtime();
    const PetscInt nbx = std::max<PetscInt>(1, (PetscInt)std::floor(c->L / (3 * sc.rmax))), nby = std::max<PetscInt>(1, (PetscInt)std::floor(c->D / (3 * sc.rmax)));
    for (;;) {
      PetscCall(Signalled(comm, &signalled));
      if (signalled) PetscCall(stopped("fill"));
      if (signalled) PetscFunctionReturn(0);
      PetscCheck(packs < c->fill_max_packs, comm, PETSC_ERR_NOT_CONVERGED,
                 "The fill did not reach -collapse_height %g m in %" PetscInt_FMT " packs (-collapse_fill_max_packs)", c->H, c->fill_max_packs);
      const int64_t gid0 = parts.empty() ? 0 : parts.back().gid + 1; // the pack's grains come after every grain there
      PetscCall(gen->Generate(sim));
      ++packs;
      const double t_pack = sim.Time();
      double       v_pack = 0;
      // A pack has settled when its own grains and all grains are slower than -collapse_fill_speed on average.
      sim.SetStepHook([&](Sim &s) -> PetscErrorCode {
        PetscFunctionBeginUser;
        if (s.StepIndex() % c->sample == 0) {
          std::vector<ParticleRecord> p;
          PetscCall(s.Gather(p));
          history.push_back({s.Time(), 0.0, MeanSpeed(p)});
          std::vector<ParticleRecord> mine(std::lower_bound(p.begin(), p.end(), gid0, [](const ParticleRecord &a, int64_t g) { return a.gid < g; }), p.end());
          v_pack = MeanSpeed(mine);
          if (s.Time() - t_pack >= c->fill_min_interval && history.back()[2] < c->fill_speed && v_pack < c->fill_speed) s.RequestStop();
        }
        PetscFunctionReturn(0);
      });
      sim.SetFinalTime(t_pack + c->fill_interval);
      PetscCall(sim.Run());
      wall += sim.WallSeconds();
      if (sim.Interrupted()) PetscCall(stopped("fill"));
      if (sim.Interrupted()) PetscFunctionReturn(0);
      PetscCall(sim.Gather(parts));
      // Free surface: the lowest of the highest grain tops over bins of x and y.
      std::vector<double> top(nbx * nby, 0.0);
      for (auto &p : parts) {
        const PetscInt ix = std::min(nbx - 1, std::max<PetscInt>(0, (PetscInt)(p.x[0] / c->L * nbx))), iy = std::min(nby - 1, std::max<PetscInt>(0, (PetscInt)(p.x[1] / c->D * nby)));
        top[ix + nbx * iy] = std::max(top[ix + nbx * iy], p.x[2] + lib[p.shape].bounding_radius);
      }
      const double surface = *std::min_element(top.begin(), top.end());
      PetscCall(PetscPrintf(comm, "fill: pack %" PetscInt_FMT " +%" PetscInt_FMT " grains (%zu in all), t %.3f s, mean speed %.3g m/s (pack %.3g m/s), lowest surface %.4f m\n", packs,
                            gen->Placed(), parts.size(), sim.Time(), history.empty() ? 0.0 : history.back()[2], v_pack, surface));
      if (surface >= c->H + sc.rmax) break;
      if (!fill_json.empty()) PetscCall(save_fill());
      if (c->wall_limit >= 0 && MPI_Wtime() - wall0 >= c->wall_limit) {
        PetscCheck(!fill_json.empty(), comm, PETSC_ERR_ARG_WRONG, "-collapse_wall_limit needs -collapse_packing FILE to keep the fill in");
        PetscCall(PetscPrintf(comm, "fill: -collapse_wall_limit %g s reached after pack %" PetscInt_FMT "; the next run continues from %s\n", c->wall_limit, packs, fill_json.c_str()));
        json j;
        j["complete"] = false, j["interrupted_phase"] = "fill", j["fill_state"] = fill_json, j["n_particles"] = (PetscInt)parts.size(), j["steps"] = sim.StepIndex(), j["time"] = sim.Time();
        j["wall_seconds"] = wall, j["fill_packs"] = packs, j["packing_reused"] = false;
        PetscCall(SummaryWrite(comm, j));
        PetscFunctionReturn(0);
      }
    }
    n_fill = (PetscInt)parts.size();
    // Relax, then trim what lies above H_i.
    PetscCall(PetscPrintf(comm, "relax: %g s\n", c->relax));
    sim.SetStepHook([&](Sim &s) -> PetscErrorCode {
      PetscFunctionBeginUser;
      if (s.StepIndex() % c->sample == 0) PetscCall(sample(s, 1));
      PetscFunctionReturn(0);
    });
    sim.SetFinalTime(sim.Time() + c->relax);
    PetscCall(Signalled(comm, &signalled));
    if (signalled) PetscCall(stopped("relax"));
    if (signalled) PetscFunctionReturn(0);
    PetscCall(sim.Run());
    wall += sim.WallSeconds();
    if (sim.Interrupted()) PetscCall(stopped("relax"));
    if (sim.Interrupted()) PetscFunctionReturn(0);
    const double H = c->H;
    PetscCall(sim.RemoveParticles([H](const ParticleRecord &p) { return p.x[2] > H; }, &trimmed));
    PetscCall(sim.Gather(parts));
    PetscCall(PetscPrintf(comm, "trim: removed %" PetscInt_FMT " grains with centres above %g m; the column holds %zu\n", trimmed, c->H, parts.size()));
    if (c->packing[0]) {
      // Checkpoint and scene into FILE.part, then renamed: a run killed meanwhile leaves no packing to reuse.
      const std::string part = std::string(c->packing) + ".part";
      PetscCall(sim.WriteCheckpoint(part));
      PetscCall(PackingSceneOf(sim, *c, &ps));
      PetscCall(PackingWriteScene(comm, part, ps));
      PetscCallMPI(MPI_Barrier(comm));
      if (rank == 0) PetscCheck(std::rename(part.c_str(), c->packing) == 0, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "Cannot rename %s to %s", part.c_str(), c->packing);
      PetscCallMPI(MPI_Barrier(comm));
      PetscCall(PetscPrintf(comm, "packing: written to %s\n", c->packing));
      packing_ready = true;
      if (rank == 0) { // the fill is done: its state goes
        std::remove((std::string(c->packing) + ".fill-" + std::to_string((long long)packs - 1) + ".h5").c_str());
        std::remove(fill_json.c_str());
      }
    }
  } else {
    PetscCall(sim.Gather(parts));
    PetscCall(PetscPrintf(comm, "packing: reusing %s (%zu grains, t %.4f s)\n", c->packing, parts.size(), sim.Time()));
  }
  PetscCheck(!parts.empty(), comm, PETSC_ERR_ARG_WRONG, "The column holds no grains after the trim at -collapse_height %g m", c->H);

  // Collapse: the gate opens now.
  const double t_gate = sim.Time();
  const PetscInt step_gate = sim.StepIndex();
  const double   xmax  = c->L + c->runout;
  const double   mass0 = Mass(sim, parts);
  const PetscInt n0    = (PetscInt)parts.size(), removed0 = sim.Removed();
  double         F0[9];
  std::vector<std::array<double, 3>> dirs0, dirs1;
  const bool     has_fabric = Fabric(sim, sc, parts, F0, &dirs0);
  std::vector<double> h0 = Profile(sim, sc, parts, xmax);
  Measures       m0 = Measure(sc, h0);
  PetscCall(sim.RemoveWallPlane("xmax"));
  PetscCall(PetscPrintf(comm, "collapse: gate x = %g m opened at t = %.4f s; column %zu grains, surface %.4f m; floor to x = %g m, at most %g s\n", c->L, t_gate, parts.size(), m0.H_f, xmax,
                        c->t_collapse));
  std::ostringstream prof;
  prof.precision(9);
  prof << "t,x,h\n";
  auto add_profile = [&](double t, const std::vector<double> &h) {
    for (size_t b = 0; b < h.size(); ++b) prof << t << "," << (b + 0.5) * sc.bin << "," << h[b] << "\n";
  };
  std::vector<std::pair<double, std::string>> views; // time after the gate, grains CSV
  double t_run0 = MPI_Wtime(); // start of the collapse Run(), for the progress lines
  PetscInt next_time = 0;
  auto snapshot = [&](Sim &s, const std::vector<ParticleRecord> &p, double t) -> PetscErrorCode {
    PetscFunctionBeginUser;
    const std::vector<double> h = Profile(s, sc, p, xmax);
    add_profile(t, h);
    if (c->plot[0]) views.emplace_back(t, GrainsCsv(s, p));
    if (t > 0) { // progress at each profile time
      const Measures mt = Measure(sc, h);
      PetscCall(PetscPrintf(comm, "collapse: t %.3f s after the gate, mean speed %.3g m/s, height %.4f m, toe %.4f m (%.1f s wall so far)\n", t, MeanSpeed(p), mt.H_f, mt.L_f,
                            wall + MPI_Wtime() - t_run0));
    }
    PetscFunctionReturn(0);
  };
  for (; next_time < c->ntimes && c->times[next_time] <= 0; ++next_time) PetscCall(snapshot(sim, parts, 0.0));
  double rest_since = -1, rest_time = -1;
  sim.SetStepHook([&](Sim &s) -> PetscErrorCode {
    PetscFunctionBeginUser;
    const double t = s.Time() - t_gate;
    const bool   at_time = next_time < c->ntimes && t >= c->times[next_time] - 0.5 * s.Dt();
    if (s.StepIndex() % c->sample == 0 || at_time) {
      std::vector<ParticleRecord> p;
      PetscCall(s.Gather(p));
      if (at_time) {
        PetscCall(snapshot(s, p, c->times[next_time]));
        ++next_time;
      }
      if (s.StepIndex() % c->sample == 0) {
        const double v = MeanSpeed(p);
        history.push_back({s.Time(), 2.0, v});
        if (v < c->rest_speed) {
          if (rest_since < 0) rest_since = t;
          if (t >= c->rest_min_time && t - rest_since >= c->rest_window) rest_time = rest_since, s.RequestStop();
        } else rest_since = -1;
      }
    }
    PetscFunctionReturn(0);
  });
  sim.SetFinalTime(t_gate + c->t_collapse);
  sim.SetResumeNote(packing_ready ? "the packing " + std::string(c->packing) + " is complete: the next run with it runs the collapse again"
                                  : "no -collapse_packing given, nothing to continue from");
  PetscCall(Signalled(comm, &signalled));
  if (signalled) PetscCall(stopped("collapse"));
  if (signalled) PetscFunctionReturn(0);
  t_run0 = MPI_Wtime();
  PetscCall(sim.Run());
  wall += sim.WallSeconds();
  const bool interrupted = sim.Interrupted(); // measured as it stands, summary marked incomplete
  if (interrupted) PetscCall(PetscPrintf(comm, "collapse: stopped by signal %d at t = %.4f s after the gate; measuring the state reached\n", InterruptSignal(), sim.Time() - t_gate));
  PetscCall(sim.Gather(parts));
  const double t_end = sim.Time() - t_gate;
  if (rest_time < 0) rest_time = t_end; // not at rest by -collapse_time (or stopped by a signal): the run's end
  std::vector<double> hf = Profile(sim, sc, parts, xmax);
  add_profile(t_end, hf);
  if (c->plot[0]) views.emplace_back(t_end, GrainsCsv(sim, parts));
  const Measures m = Measure(sc, hf);
  double         F1[9];
  Fabric(sim, sc, parts, F1, &dirs1);
  const double   mass1 = Mass(sim, parts);
  const PetscInt lost  = sim.Removed() - removed0;
  PetscInt       npairs = 0, nwall = 0;
  if (c->contacts) {
    PetscCall(sim.WriteSnapshot());
    PetscCall(WriteContacts(sim, parts, &npairs, &nwall));
  }
  PetscCall(PetscPrintf(comm,
                        "collapse: %s at t = %.3f s after the gate; H_f %.4f m, L_f %.4f m (dL/L_i %.3f), repose angle %.2f deg (R^2 %.3f over %" PetscInt_FMT " bins), %" PetscInt_FMT
                        " grains lost\n",
                        rest_time < t_end ? "at rest" : "stopped", rest_time, m.H_f, m.L_f, (m.L_f - c->L) / c->L, m.theta, m.r2, m.fit_points, lost));

  // Outputs.
  if (c->profile[0]) PetscCall(WriteFileAtomic(comm, c->profile, prof.str()));
  std::ostringstream sp;
  sp.precision(9);
  sp << "t,phase,mean_speed\n";
  for (auto &r : history) sp << r[0] - t_gate << "," << (r[1] == 0 ? "fill" : r[1] == 1 ? "relax" : "collapse") << "," << r[2] << "\n";
  if (c->speed[0]) PetscCall(WriteFileAtomic(comm, c->speed, sp.str()));
  if (c->plot[0]) {
    const std::string pre = c->plot;
    PetscCall(WriteFileAtomic(comm, pre + "_profile.csv", prof.str()));
    PetscCall(WriteFileAtomic(comm, pre + "_speed.csv", sp.str()));
    for (auto &vw : views) {
      char name[64];
      PetscCall(PetscSNPrintf(name, sizeof(name), "_grains_t%.3f.csv", vw.first));
      PetscCall(WriteFileAtomic(comm, pre + name, vw.second));
    }
    if (has_fabric) {
      std::ostringstream o;
      o << "phase,dx,dy,dz\n";
      for (auto &d : dirs0) o << "initial," << d[0] << "," << d[1] << "," << d[2] << "\n";
      for (auto &d : dirs1) o << "final," << d[0] << "," << d[1] << "," << d[2] << "\n";
      PetscCall(WriteFileAtomic(comm, pre + "_fabric.csv", o.str()));
    }
    {
      std::ostringstream o;
      o.precision(9);
      o << "{\"L_i\": " << c->L << ", \"H_i\": " << m0.H_f << ", \"H_f\": " << m.H_f << ", \"L_f\": " << m.L_f << ", \"theta\": " << m.theta << ", \"x_crest\": " << m.x_crest << ", \"intercept\": " << m.intercept
        << ", \"depth\": " << c->D << ", \"runout\": " << c->runout << "}\n";
      PetscCall(WriteFileAtomic(comm, pre + "_measures.json", o.str()));
    }
    if (rank == 0) {
      const std::string cmd = "/usr/bin/python3 " REEF_SOURCE_DIR "/scripts/plot_collapse.py '" + pre + "'";
      if (std::system(cmd.c_str()) != 0) PetscCall(PetscPrintf(PETSC_COMM_SELF, "warning: the plotting script failed: %s\n", cmd.c_str()));
    }
  }
  json j;
  j["n_particles"]      = (PetscInt)parts.size();
  j["n_initial"]        = n0;
  j["initial_height"]   = m0.H_f;
  j["target_height"]    = c->H;
  j["initial_length"]   = c->L;
  j["depth"]            = c->D;
  j["final_height"]     = m.H_f;
  j["runout_length"]    = m.L_f;
  j["runout_ratio"]     = (m.L_f - c->L) / c->L;
  j["repose_angle"]     = m.theta;
  j["repose_fit_r2"]    = m.r2;
  j["repose_fit_bins"]  = m.fit_points;
  j["crest_x"]          = m.x_crest;
  j["rest_time"]        = rest_time;
  j["at_rest"]          = rest_time < t_end;
  j["collapse_time"]    = t_end;
  j["steps"]            = sim.StepIndex();
  j["collapse_steps"]   = sim.StepIndex() - step_gate;
  j["wall_seconds"]     = wall;
  {
    double cpu;
    PetscCall(CpuSeconds(comm, &cpu));
    j["cpu_seconds"] = cpu;
  }
  j["lost"]             = lost;
  j["mass_initial"]     = mass0;
  j["mass_final"]       = mass1;
  j["mass_lost"]        = mass0 - mass1;
  j["packing_reused"]   = (bool)reuse;
  if (interrupted) j["interrupted_phase"] = "collapse";
  j["fill_packs"]       = packs;
  j["fill_grains"]      = n_fill;
  j["trimmed"]          = trimmed;
  j["fill_time"]        = reuse ? 0.0 : t_gate - t0_fill - c->relax;
  j["gate_time"]        = t_gate;
  j["dt"]               = sim.Dt();
  j["profile_bin"]      = sc.bin;
  j["mean_diameter"]    = sc.dmean;
  j["contact_pairs"]    = npairs;
  j["wall_contacts"]    = nwall;
  j["ranks"]            = size;
  {
    SimStats st;
    PetscCall(sim.Stats(&st));
    j["asleep"]              = st.n_asleep;            // frozen at the end (-sleep_velocity)
    j["sleep_pairs_skipped"] = st.sleep_pairs_skipped; // pair evaluations the frozen pairs saved
  }
  j["seconds_per_particle_step"] = wall / std::max(1.0, (double)parts.size() * (double)std::max<PetscInt>(1, sim.StepIndex() - (reuse ? step_gate : 0)));
  if (has_fabric) {
    j["fabric_initial"] = {F0[0], F0[4], F0[8]};
    j["fabric_final"]   = {F1[0], F1[4], F1[8]};
  }
  PetscCall(SummaryWrite(comm, j));
  PetscFunctionReturn(0);
}

} // namespace

int main(int argc, char **argv)
{
  AppCtx ctx;
  PetscCall(ReefInitialize(&argc, &argv, NULL, help));
  PetscCall(ProcessOptions(&ctx));
  PetscCall(Run(&ctx));
  PetscCall(ReefFinalize());
  return 0;
}
