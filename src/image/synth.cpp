// Synthetic coral-sand CT volumes with exact truth (see include/reef/ctsynth.hpp).
#include <reef/ctsynth.hpp>
#include <reef/morph.hpp>
#include <reef/sys.hpp>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <random>

namespace reef {

namespace {

const int NT = 96, NP = 192; // radial-function table (theta rows 0..NT, phi columns periodic)

struct Bump {
  Eigen::Vector3d d;
  double          a, w;
};

// Star-shaped envelope r(u) in the body frame, tabulated with |grad F| for F = rho - r(u).
struct Envelope {
  double              A = 1, B = 1, C = 1, p = 2, scale = 1;
  std::vector<Bump>   bumps;
  std::vector<double> r, gn; // (NT+1) x NP
  double              rmax = 0;
  double              Raw(const Eigen::Vector3d &u) const
  {
    const double s = std::pow(std::fabs(u(0)) / A, p) + std::pow(std::fabs(u(1)) / B, p) + std::pow(std::fabs(u(2)) / C, p);
    double       d = 0;
    for (const auto &b : bumps) d += b.a * std::exp(-(1 - u.dot(b.d)) / (b.w * b.w));
    return std::pow(s, -1.0 / p) * (1 + d);
  }
  void Build()
  {
    r.assign((NT + 1) * NP, 0);
    gn.assign((NT + 1) * NP, 1);
    for (int t = 0; t <= NT; ++t)
      for (int f = 0; f < NP; ++f) {
        const double th = M_PI * t / NT, ph = 2 * M_PI * f / NP;
        r[t * NP + f]   = Raw(Eigen::Vector3d(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)));
      }
    double V = 0;
    for (int t = 0; t < NT; ++t)
      for (int f = 0; f < NP; ++f) {
        const double th = M_PI * (t + 0.5) / NT, rr = 0.5 * (r[t * NP + f] + r[(t + 1) * NP + f]);
        V += rr * rr * rr / 3 * std::sin(th) * (M_PI / NT) * (2 * M_PI / NP);
      }
    vol1 = V;
    for (int t = 0; t <= NT; ++t)
      for (int f = 0; f < NP; ++f) {
        const int    tp = std::min(NT, t + 1), tm = std::max(0, t - 1);
        const double dth = (r[tp * NP + f] - r[tm * NP + f]) / (M_PI * (tp - tm) / NT);
        const double st  = std::max(std::sin(M_PI * t / NT), 1e-3);
        const double dph = (r[t * NP + (f + 1) % NP] - r[t * NP + (f + NP - 1) % NP]) / (2 * 2 * M_PI / NP) / st;
        const double g   = std::sqrt(dth * dth + dph * dph) / r[t * NP + f];
        gn[t * NP + f]   = std::sqrt(1 + g * g);
      }
  }
  double vol1 = 0; // volume at scale 1
  void   SetScale(double s)
  {
    for (auto &x : r) x *= s / scale;
    scale = s;
    rmax  = *std::max_element(r.begin(), r.end());
  }
  // r(u) and |grad F| at direction u (unit).
  void Eval(const Eigen::Vector3d &u, double *rr, double *g) const
  {
    const double th = std::acos(std::clamp(u(2), -1.0, 1.0)) * NT / M_PI;
    double       ph = std::atan2(u(1), u(0));
    if (ph < 0) ph += 2 * M_PI;
    ph *= NP / (2 * M_PI);
    const int    t0 = std::min(NT - 1, (int)th), f0 = (int)ph % NP, f1 = (f0 + 1) % NP;
    const double a = th - t0, b = ph - std::floor(ph);
    auto         L = [&](const std::vector<double> &T) {
      return (1 - a) * ((1 - b) * T[t0 * NP + f0] + b * T[t0 * NP + f1]) + a * ((1 - b) * T[(t0 + 1) * NP + f0] + b * T[(t0 + 1) * NP + f1]);
    };
    *rr = L(r);
    *g  = L(gn);
  }
  // Signed distance estimate (m), > 0 outside.
  double Sd(const Eigen::Vector3d &b) const
  {
    const double rho = b.norm();
    if (rho < 1e-12) return -rmax;
    double rr, g;
    Eval(b / rho, &rr, &g);
    return (rho - rr) / g;
  }
};

struct Prim { // sphere (p == q) or capsule, body frame
  Eigen::Vector3d p, q;
  double          r;
};

double SegDist(const Eigen::Vector3d &x, const Eigen::Vector3d &p, const Eigen::Vector3d &q)
{
  const Eigen::Vector3d d = q - p;
  const double          l = d.squaredNorm();
  const double          t = l > 0 ? std::clamp((x - p).dot(d) / l, 0.0, 1.0) : 0.0;
  return (x - p - t * d).norm();
}

struct Particle {
  SynthParticle    info;
  Envelope         env;
  Eigen::Matrix3d  Q;
  Eigen::Vector3d  c; // world centre (m)
  std::vector<Prim> prims;
  double           phi_target = 0.3;
};

double U(std::mt19937_64 &g, double a, double b) { return std::uniform_real_distribution<double>(a, b)(g); }

// Capsule round the (star-shaped) envelope along its body x axis: segment half length X, radius R
// (R the largest distance from the axis; X the shortest segment that then holds every surface point).
void EnvelopeCapsule(const Envelope &e, double *X, double *R)
{
  *X = *R = 0;
  for (int pass = 0; pass < 2; ++pass)
    for (int t = 0; t <= NT; ++t)
      for (int f = 0; f < NP; ++f) {
        const double th = M_PI * t / NT, ph = 2 * M_PI * f / NP, r = e.r[t * NP + f];
        const double ux = std::sin(th) * std::cos(ph), x = std::fabs(r * ux), rho = r * std::sqrt(std::max(0.0, 1 - ux * ux));
        if (pass == 0) *R = std::max(*R, rho);
        else *X = std::max(*X, x - std::sqrt(std::max(0.0, (*R) * (*R) - rho * rho)));
      }
  *R *= 1.01; // the table is sampled
}

// Distance between segments p1-q1 and p2-q2 (Ericson, Real-Time Collision Detection 5.1.9).
double SegSeg(const Eigen::Vector3d &p1, const Eigen::Vector3d &q1, const Eigen::Vector3d &p2, const Eigen::Vector3d &q2)
{
  const Eigen::Vector3d d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double          a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double                s = 0, t = 0;
  if (a <= 1e-30 && e <= 1e-30) return r.norm();
  if (a <= 1e-30) t = std::clamp(f / e, 0.0, 1.0);
  else {
    const double c = d1.dot(r);
    if (e <= 1e-30) s = std::clamp(-c / a, 0.0, 1.0);
    else {
      const double b = d1.dot(d2), den = a * e - b * b;
      s              = den > 1e-30 ? std::clamp((b * f - c * e) / den, 0.0, 1.0) : 0.0;
      t              = (b * s + f) / e;
      if (t < 0) {
        t = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1) {
        t = 1;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return (p1 + d1 * s - (p2 + d2 * t)).norm();
}

void DrawEnvelope(bool stick, std::mt19937_64 &g, Envelope *e)
{
  *e = Envelope();
  if (stick) {
    e->B = U(g, 0.30, 0.44);
    e->C = U(g, 0.24, e->B);
    e->p = U(g, 2.4, 3.0);
  } else {
    e->B = U(g, 0.70, 0.95);
    e->C = U(g, 0.50, std::min(0.72, e->B));
    e->p = U(g, 2.0, 2.3);
  }
  const int nb = stick ? 8 : 16;
  for (int i = 0; i < nb; ++i) {
    Eigen::Vector3d d(U(g, -1, 1), U(g, -1, 1), U(g, -1, 1));
    if (d.norm() < 1e-3) d = Eigen::Vector3d(1, 0, 0);
    e->bumps.push_back({d.normalized(), stick ? U(g, -0.05, 0.09) : U(g, -0.09, 0.16), stick ? U(g, 0.25, 0.5) : U(g, 0.28, 0.6)});
  }
  e->Build();
}

// Descriptors of the envelope on a check grid of about 100 voxels across.
PetscErrorCode CheckEnvelope(const Envelope &e, double hc, Morphology *m)
{
  PetscFunctionBegin;
  double ext[3] = {0, 0, 0}; // body-frame half extents
  for (int t = 0; t <= NT; ++t)
    for (int f = 0; f < NP; ++f) {
      const double th = M_PI * t / NT, ph = 2 * M_PI * f / NP, r = e.r[t * NP + f];
      const double u[3] = {std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)};
      for (int a = 0; a < 3; ++a) ext[a] = std::max(ext[a], std::fabs(r * u[a]));
    }
  Index3 n;
  for (int a = 0; a < 3; ++a) n[a] = (std::int64_t)std::ceil(2 * ext[a] / hc) + 4;
  Mask M;
  PetscCallCXX(M.resize(n, 0));
  M.h = hc;
  for (std::int64_t k = 0; k < n[2]; ++k)
    for (std::int64_t j = 0; j < n[1]; ++j)
      for (std::int64_t i = 0; i < n[0]; ++i) {
        Eigen::Vector3d b((i - 0.5 * (n[0] - 1)) * hc, (j - 0.5 * (n[1] - 1)) * hc, (k - 0.5 * (n[2] - 1)) * hc);
        M.v[(size_t)M.idx(i, j, k)] = e.Sd(b) <= 0;
      }
  MorphOptions o;
  o.pores = false;
  PetscCall(MorphCompute(M, nullptr, o, m, nullptr));
  PetscFunctionReturn(0);
}

bool InRange(bool stick, const Morphology &m)
{
  const double t = 0.03; // keep clear of the range ends: the scan resolution moves values a little
  if (stick) return m.a_yx > 0.2 + t && m.a_yx < 0.5 - t && m.a_zx > 0.2 + t && m.a_zx < 0.5 - t && m.sphericity > 0.7 + t && m.sphericity < 0.85 - t &&
                    m.roundness > 0.45 + t && m.roundness < 0.75 - t;
  return m.a_yx > 0.5 + t && m.a_yx < 1.0 - t && m.a_zx > 0.4 + t && m.a_zx < 0.8 - t && m.sphericity > 0.8 + t && m.sphericity < 0.95 - t &&
         m.roundness > 0.55 + t && m.roundness < 0.8 - t;
}

// Chambers, throats and small pores in the body frame.
void DrawPores(const SynthOptions &o, std::mt19937_64 &g, Particle *P)
{
  const Envelope &e    = P->env;
  const double    Vapp = e.vol1 * std::pow(e.scale, 3);
  const double    Vc = P->phi_target * o.chamber_share * Vapp, Vs = P->phi_target * (1 - o.chamber_share) * Vapp;
  auto            inside = [&](double margin, Eigen::Vector3d *b) {
    for (int t = 0; t < 10000; ++t) {
      Eigen::Vector3d x(U(g, -1, 1) * e.rmax, U(g, -1, 1) * e.rmax, U(g, -1, 1) * e.rmax);
      if (-e.Sd(x) >= margin) {
        *b = x;
        return true;
      }
    }
    return false;
  };
  std::vector<Prim> ch;
  double            acc = 0;
  for (int it = 0; it < 100000 && acc < 1.2 * Vc; ++it) { // overlaps take back about a sixth
    const double    rho = U(g, o.chamber_rmin, o.chamber_rmax);
    Eigen::Vector3d b;
    if (!inside(rho + 0.35e-3, &b)) continue;
    ch.push_back({b, b, rho});
    acc += 4 * M_PI / 3 * rho * rho * rho;
  }
  P->info.chambers = (std::int64_t)ch.size();
  for (auto &c : ch) P->prims.push_back(c);
  // Throats: each chamber to its nearest earlier chamber; some shallow chambers to the surface.
  for (size_t i = 1; i < ch.size(); ++i) {
    size_t best = 0;
    for (size_t j = 1; j < i; ++j)
      if ((ch[j].p - ch[i].p).norm() < (ch[best].p - ch[i].p).norm()) best = j;
    P->prims.push_back({ch[i].p, ch[best].p, o.throat_r * U(g, 0.7, 1.3)});
    ++P->info.throats;
  }
  for (size_t i = 0; i < ch.size(); ++i)
    if (-e.Sd(ch[i].p) < ch[i].r + 1.2e-3 && U(g, 0, 1) < 0.5) {
      const Eigen::Vector3d u = ch[i].p.normalized();
      double                rr, gg;
      e.Eval(u, &rr, &gg);
      P->prims.push_back({ch[i].p, u * (rr + 0.3e-3), o.throat_r * U(g, 0.7, 1.2)});
      ++P->info.open_throats;
    }
  // Small pores, diameters 2 pore_rmin .. 2 pore_rmax; one in six may cut the surface (open pores).
  acc = 0;
  for (int it = 0; it < 2000000 && acc < 1.05 * Vs; ++it) {
    const double    rho = U(g, o.pore_rmin, o.pore_rmax);
    const bool      open = U(g, 0, 1) < 1.0 / 6;
    Eigen::Vector3d b;
    if (!inside(open ? 0.0 : rho + 1e-4, &b)) continue;
    P->prims.push_back({b, b, rho});
    acc += 4 * M_PI / 3 * rho * rho * rho;
    ++P->info.pores;
  }
}

std::uint64_t Mix(std::uint64_t x)
{
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// The shape of particle p: an envelope of equivalent diameter ed, redrawn (with check_ranges)
// until its descriptors fall in the paper's ranges, else the closest of 40 draws.
PetscErrorCode DrawParticleShape(const SynthOptions &o, bool stick, double ed, std::mt19937_64 &g, Particle *p)
{
  PetscFunctionBegin;
  Morphology best;
  double     bestScore = 1e300;
  Envelope   bestEnv;
  for (int attempt = 0; attempt < (o.check_ranges ? 40 : 1); ++attempt) {
    Envelope e;
    DrawEnvelope(stick, g, &e);
    e.SetScale(std::cbrt(M_PI / 6 * ed * ed * ed / e.vol1));
    if (!o.check_ranges) {
      bestEnv = e;
      break;
    }
    Morphology m;
    PetscCall(CheckEnvelope(e, std::max(o.voxel, ed / 100), &m));
    p->info.attempts   = attempt + 1;
    const double score = InRange(stick, m) ? 0 : 1 + std::fabs(m.roundness - (stick ? 0.6 : 0.67)) + std::fabs(m.sphericity - (stick ? 0.78 : 0.88));
    if (score < bestScore) {
      bestScore = score;
      best      = m;
      bestEnv   = e;
    }
    if (score == 0) break;
  }
  p->env = bestEnv;
  if (o.check_ranges) {
    p->info.a_yx       = best.a_yx;
    p->info.a_zx       = best.a_zx;
    p->info.sphericity = best.sphericity;
    p->info.roundness  = best.roundness;
  }
  PetscFunctionReturn(0);
}

void SetOrientation(const Eigen::Quaterniond &q, Particle *p)
{
  p->Q           = q.toRotationMatrix();
  p->info.quat[0] = q.x();
  p->info.quat[1] = q.y();
  p->info.quat[2] = q.z();
  p->info.quat[3] = q.w();
}

// The N particles' labels, types, shapes, orientations and target porosities, in label order.
PetscErrorCode DrawParticles(const SynthOptions &o, PetscInt N, std::mt19937_64 &g, std::vector<Particle> *P)
{
  PetscFunctionBegin;
  PetscCallCXX(P->assign((size_t)N, Particle()));
  for (PetscInt i = 0; i < N; ++i) {
    Particle  &p     = (*P)[(size_t)i];
    const bool stick = i >= o.nlump;
    p.info.label     = (std::uint32_t)(i + 1);
    p.info.type      = stick ? "stick" : "lump";
    const double ed  = U(g, o.dmin, o.dmax);
    PetscCall(DrawParticleShape(o, stick, ed, g, &p));
    Eigen::Quaterniond q(Eigen::Vector4d(U(g, -1, 1), U(g, -1, 1), U(g, -1, 1), U(g, -1, 1)).normalized());
    SetOrientation(q, &p);
    p.phi_target = std::clamp(o.porosity + U(g, -0.04, 0.04), 0.0, 0.6);
  }
  PetscFunctionReturn(0);
}

// The container's inside: a cylinder of diameter D (inner radius Ri) and height H.
struct Column {
  double D, Ri, H;
};

// Auto height: one column of particles, each at a random offset from the axis; sets c->H.
void PlaceInColumn(const SynthOptions &o, std::mt19937_64 &g, Column *c, std::vector<Particle> *P)
{
  double z = o.gap;
  for (auto &p : *P) {
    const double rr = c->Ri - p.env.rmax - o.gap, a = U(g, 0, 2 * M_PI), s = rr > 0 ? U(g, 0, rr) : 0;
    z += p.env.rmax;
    p.c = Eigen::Vector3d(0.5 * c->D + s * std::cos(a), 0.5 * c->D + s * std::sin(a), z);
    z += p.env.rmax + o.gap;
  }
  c->H = z;
}

// Random sequential placement in the column, largest first so that the small ones fill the gaps;
// P comes back in label order.
PetscErrorCode PlaceRandom(const SynthOptions &o, std::mt19937_64 &g, const Column &c, std::vector<Particle> *Pp)
{
  const double D = c.D, Ri = c.Ri, H = c.H;
  PetscFunctionBegin;
  std::vector<size_t> ord(Pp->size());
  for (size_t i = 0; i < ord.size(); ++i) ord[i] = i;
  std::stable_sort(ord.begin(), ord.end(), [&](size_t a, size_t b) { return (*Pp)[a].env.rmax > (*Pp)[b].env.rmax; });
  std::vector<Particle> S;
  for (size_t i : ord) S.push_back(std::move((*Pp)[i]));
  Pp->swap(S);
  std::vector<Particle> &P = *Pp;
  // Capsules round the envelopes keep particles apart far less wastefully than bounding spheres;
  // each try draws a new orientation too.
  std::vector<double>          X(P.size()), R(P.size());
  std::vector<Eigen::Vector3d> e0(P.size()), e1(P.size());
  for (size_t i = 0; i < P.size(); ++i) EnvelopeCapsule(P[i].env, &X[i], &R[i]);
  for (size_t i = 0; i < P.size(); ++i) {
    bool ok = false;
    for (int t = 0; t < 20000 && !ok; ++t) {
      Eigen::Quaterniond q(Eigen::Vector4d(U(g, -1, 1), U(g, -1, 1), U(g, -1, 1), U(g, -1, 1)).normalized());
      const Eigen::Matrix3d Q = q.toRotationMatrix();
      const Eigen::Vector3d ax = Q.col(0) * X[i];
      const double          a = U(g, 0, 2 * M_PI), s = std::sqrt(U(g, 0, 1)) * Ri;
      const Eigen::Vector3d cc(0.5 * D + s * std::cos(a), 0.5 * D + s * std::sin(a), U(g, 0, H));
      const Eigen::Vector3d p0 = cc - ax, p1 = cc + ax;
      ok = true;
      for (const auto &pe : {p0, p1}) {
        const double rr = std::hypot(pe(0) - 0.5 * D, pe(1) - 0.5 * D);
        ok = ok && rr + R[i] + o.gap <= Ri && pe(2) - R[i] - o.gap >= 0 && pe(2) + R[i] + o.gap <= H;
      }
      for (size_t j = 0; j < i && ok; ++j) ok = SegSeg(p0, p1, e0[j], e1[j]) >= R[i] + R[j] + o.gap;
      if (ok) {
        P[i].c = cc;
        SetOrientation(q, &P[i]);
        e0[i] = p0;
        e1[i] = p1;
      }
    }
    PetscCheck(ok, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE,
               "Particle %d of %d does not fit in a cylinder of diameter %g m and height %g m; raise -ctgen_cylinder_diameter/-ctgen_height or lower -ctgen_nlump/-ctgen_nstick",
               (int)i + 1, (int)P.size(), D, H);
  }
  std::sort(P.begin(), P.end(), [](const Particle &a, const Particle &b) { return a.info.label < b.info.label; });
  PetscFunctionReturn(0);
}

const double FS = 65535; // full scale of the grey values

// The volume's grid, and the background: gel inside the wall, the wall, air outside
// (partial-volume ramps of one voxel); labels (if any) all 0.
PetscErrorCode RenderBackground(const SynthOptions &o, const Column &c, Volume *grey, Grid<std::uint16_t> *labels)
{
  const double h = o.voxel, D = c.D, Ri = c.Ri, H = c.H;
  PetscFunctionBegin;
  grey->n      = {(std::int64_t)std::ceil(D / h), (std::int64_t)std::ceil(D / h), (std::int64_t)std::ceil(H / h)};
  grey->origin = {0, 0, 0};
  grey->h      = h;
  grey->scale  = 1;
  grey->offset = 0;
  grey->dtype  = "uint16";
  grey->source = "synthetic";
  PetscCallCXX(grey->v.assign((size_t)grey->size(), 0));
  if (labels) {
    labels->n      = grey->n;
    labels->origin = {0, 0, 0};
    labels->h      = h;
    PetscCallCXX(labels->v.assign((size_t)grey->size(), 0));
  }
  std::vector<float> bg((size_t)(grey->n[0] * grey->n[1]));
  for (std::int64_t j = 0; j < grey->n[1]; ++j)
    for (std::int64_t i = 0; i < grey->n[0]; ++i) {
      const double rr  = std::hypot((i + 0.5) * h - 0.5 * D, (j + 0.5) * h - 0.5 * D);
      const double fin = std::clamp(0.5 - (rr - Ri) / h, 0.0, 1.0), fout = std::clamp(0.5 - (rr - 0.5 * D) / h, 0.0, 1.0);
      bg[(size_t)(i + grey->n[0] * j)] = (float)(FS * (o.grey_gel * fin + o.grey_wall * (fout - fin) + o.grey_air * (1 - fout)));
    }
  for (std::int64_t k = 0; k < grey->n[2]; ++k)
    for (std::int64_t q = 0; q < grey->n[0] * grey->n[1]; ++q) grey->v[(size_t)(q + k * grey->n[0] * grey->n[1])] = (std::uint16_t)(bg[(size_t)q] + 0.5);
  PetscFunctionReturn(0);
}

// The crop of particle p: the voxels of the tight world box of its rotated envelope, padded
// by bpad voxels, clipped to the volume; every value 1e9 (no primitive near).
PetscErrorCode ParticleCrop(const Particle &p, const Volume &grey, int bpad, Field *F)
{
  const double h = grey.h;
  PetscFunctionBegin;
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (int t = 0; t <= NT; ++t)
    for (int f = 0; f < NP; ++f) {
      const double    th = M_PI * t / NT, ph = 2 * M_PI * f / NP;
      Eigen::Vector3d w = p.c + p.Q * (p.env.r[t * NP + f] * Eigen::Vector3d(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)));
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], w(a));
        hi[a] = std::max(hi[a], w(a));
      }
    }
  Index3 n0, m;
  for (int a = 0; a < 3; ++a) {
    n0[a] = std::max<std::int64_t>(0, (std::int64_t)std::floor(lo[a] / h) - bpad - 2);
    m[a]  = std::min<std::int64_t>(grey.n[a], (std::int64_t)std::ceil(hi[a] / h) + bpad + 3) - n0[a];
  }
  PetscCallCXX(F->resize(m, 1e9f));
  F->origin = n0;
  F->h      = h;
  PetscFunctionReturn(0);
}

// Pores: the min of the primitives' signed distances (m) into the crop, each in its box.
void RenderPores(const Particle &p, Field *F)
{
  const double  h = F->h;
  const Index3 &n0 = F->origin, &m = F->n;
  for (const auto &pr : p.prims) {
    const Eigen::Vector3d a = p.c + p.Q * pr.p, b = p.c + p.Q * pr.q;
    std::int64_t          blo[3], bhi[3];
    for (int d = 0; d < 3; ++d) {
      blo[d] = std::max<std::int64_t>(0, (std::int64_t)std::floor((std::min(a(d), b(d)) - pr.r) / h - 1.5) - n0[d]);
      bhi[d] = std::min<std::int64_t>(m[d] - 1, (std::int64_t)std::ceil((std::max(a(d), b(d)) + pr.r) / h + 1.5) - n0[d]);
    }
    for (std::int64_t k = blo[2]; k <= bhi[2]; ++k)
      for (std::int64_t j = blo[1]; j <= bhi[1]; ++j)
        for (std::int64_t i = blo[0]; i <= bhi[0]; ++i) {
          const Eigen::Vector3d x((n0[0] + i + 0.5) * h, (n0[1] + j + 0.5) * h, (n0[2] + k + 0.5) * h);
          const float           sd = (float)(SegDist(x, a, b) - pr.r);
          float                &v  = F->v[(size_t)F->idx(i, j, k)];
          v                        = std::min(v, sd);
        }
  }
}

// The envelope minus the pores: F becomes the solid fraction, labels (if any) mark the
// envelope fraction >= 0.5, and p's truth gets the exact sums of the fractions.
void RenderSolid(Particle &p, Field *F, Grid<std::uint16_t> *labels)
{
  const double  h = F->h;
  const Index3 &n0 = F->origin, &m = F->n;
  double        sumS = 0, sumE = 0, cen[3] = {0, 0, 0};
  for (std::int64_t k = 0; k < m[2]; ++k)
    for (std::int64_t j = 0; j < m[1]; ++j)
      for (std::int64_t i = 0; i < m[0]; ++i) {
        const Eigen::Vector3d x((n0[0] + i + 0.5) * h, (n0[1] + j + 0.5) * h, (n0[2] + k + 0.5) * h);
        const double          sde = p.env.Sd(p.Q.transpose() * (x - p.c));
        const double          e   = std::clamp(0.5 - sde / h, 0.0, 1.0);
        float                &v   = F->v[(size_t)F->idx(i, j, k)];
        const double          pf  = std::clamp(0.5 - v / h, 0.0, 1.0);
        const double          s   = std::min(e, 1 - pf);
        v                         = (float)s;
        sumS += s;
        sumE += e;
        cen[0] += e * x(0);
        cen[1] += e * x(1);
        cen[2] += e * x(2);
        if (labels && e >= 0.5) labels->v[(size_t)labels->idx(n0[0] + i, n0[1] + j, n0[2] + k)] = (std::uint16_t)p.info.label;
      }
  const double hv            = h * h * h;
  p.info.solid_volume        = sumS * hv;
  p.info.apparent_volume     = sumE * hv;
  p.info.porosity            = 1 - sumS / sumE;
  p.info.equivalent_diameter = std::cbrt(6 * p.info.apparent_volume / M_PI);
  for (int a = 0; a < 3; ++a) {
    p.info.center[a]   = p.c(a);
    p.info.centroid[a] = cen[a] / sumE;
  }
}

// Particle p into the grey volume (and labels): its crop's solid fraction, blurred, raises the
// gel's grey to the solid's.
PetscErrorCode RenderParticle(const SynthOptions &o, Particle &p, Volume *grey, Grid<std::uint16_t> *labels)
{
  const int bpad = (int)std::ceil(3 * o.blur) + 2;
  Field     F;
  PetscFunctionBegin;
  PetscCall(ParticleCrop(p, *grey, bpad, &F));
  RenderPores(p, &F);
  RenderSolid(p, &F, labels);
  PetscCall(FieldGaussian(&F, o.blur));
  const Index3 &n0 = F.origin, &m = F.n;
  for (std::int64_t k = 0; k < m[2]; ++k)
    for (std::int64_t j = 0; j < m[1]; ++j)
      for (std::int64_t i = 0; i < m[0]; ++i) {
        const float s = F.v[(size_t)F.idx(i, j, k)];
        if (s < 1e-5f) continue;
        std::uint16_t &gv = grey->v[(size_t)grey->idx(n0[0] + i, n0[1] + j, n0[2] + k)];
        gv                = (std::uint16_t)std::clamp(gv + FS * (o.grey_solid - o.grey_gel) * s + 0.5, 0.0, FS);
      }
  PetscFunctionReturn(0);
}

// Noise: a counter-based generator, so the result does not depend on the order of work.
void AddNoise(const SynthOptions &o, Volume *grey)
{
  if (!(o.noise > 0)) return;
  const double s = o.noise * FS;
  for (std::int64_t i = 0; i + 1 < grey->size(); i += 2) {
    const std::uint64_t a = Mix(o.seed * 0x1000193ull ^ (std::uint64_t)i), b = Mix(a);
    const double        u1 = ((a >> 11) + 0.5) * (1.0 / 9007199254740992.0), u2 = ((b >> 11) + 0.5) * (1.0 / 9007199254740992.0);
    const double        r = std::sqrt(-2 * std::log(u1));
    grey->v[(size_t)i]     = (std::uint16_t)std::clamp(grey->v[(size_t)i] + s * r * std::cos(2 * M_PI * u2) + 0.5, 0.0, FS);
    grey->v[(size_t)i + 1] = (std::uint16_t)std::clamp(grey->v[(size_t)i + 1] + s * r * std::sin(2 * M_PI * u2) + 0.5, 0.0, FS);
  }
}

} // namespace

PetscErrorCode SynthGenerate(const SynthOptions &o, Volume *grey, Grid<std::uint16_t> *labels, std::vector<SynthParticle> *truth)
{
  PetscFunctionBegin;
  const PetscInt N = o.nlump + o.nstick;
  PetscCheck(N >= 1, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-ctgen_nlump %d -ctgen_nstick %d: at least one particle is needed", (int)o.nlump, (int)o.nstick);
  PetscCheck(N < 65535, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "%d particles: at most 65534 fit uint16 truth labels", (int)N);
  PetscCheck(o.voxel > 0 && o.voxel < 1e-2, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-ctgen_voxel %g; valid voxel sizes are 0 < h < 0.01 m", o.voxel);
  PetscCheck(o.dmin > 0 && o.dmax >= o.dmin, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-ctgen_dmin %g -ctgen_dmax %g: need 0 < dmin <= dmax", o.dmin, o.dmax);
  std::mt19937_64       g(o.seed);
  std::vector<Particle> P;
  PetscCall(DrawParticles(o, N, g, &P));
  // Container: auto size is one column of particles; otherwise random sequential placement.
  double rbmax = 0;
  for (auto &p : P) rbmax = std::max(rbmax, p.env.rmax);
  Column c;
  c.D = o.cylinder_diameter, c.H = o.height;
  if (c.D <= 0) c.D = 2 * (rbmax + o.gap + o.wall) + 4 * o.voxel;
  c.Ri = 0.5 * c.D - o.wall;
  PetscCheck(c.Ri > rbmax + o.gap, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE,
             "-ctgen_cylinder_diameter %g m is too small for a particle of bounding radius %g m (need > %g m)", c.D, rbmax, 2 * (rbmax + o.gap + o.wall));
  if (c.H <= 0) PlaceInColumn(o, g, &c, &P);
  else PetscCall(PlaceRandom(o, g, c, &P));
  for (auto &p : P) DrawPores(o, g, &p);
  PetscCall(RenderBackground(o, c, grey, labels));
  for (auto &p : P) { // one crop each
    PetscCall(RenderParticle(o, p, grey, labels));
    PetscCallCXX(truth->push_back(p.info));
  }
  AddNoise(o, grey);
  PetscFunctionReturn(0);
}

PetscErrorCode SynthOptionsFromOptions(const char prefix[], SynthOptions *o)
{
  PetscFunctionBegin;
  PetscOptionsBegin(PETSC_COMM_SELF, prefix, "Synthetic coral-sand CT volume", "SynthGenerate");
  PetscCall(PetscOptionsBoundedInt("-ctgen_nlump", "Lump-like particles", "", o->nlump, &o->nlump, NULL, 0));
  PetscCall(PetscOptionsBoundedInt("-ctgen_nstick", "Stick-like particles", "", o->nstick, &o->nstick, NULL, 0));
  PetscCall(PetscOptionsReal("-ctgen_voxel", "Voxel size (m)", "", o->voxel, &o->voxel, NULL));
  PetscCall(PetscOptionsReal("-ctgen_cylinder_diameter", "Container diameter (m), 0: fit the particles", "", o->cylinder_diameter, &o->cylinder_diameter, NULL));
  PetscCall(PetscOptionsReal("-ctgen_height", "Container height (m), 0: one column of particles", "", o->height, &o->height, NULL));
  PetscCall(PetscOptionsReal("-ctgen_dmin", "Smallest equivalent diameter (m)", "", o->dmin, &o->dmin, NULL));
  PetscCall(PetscOptionsReal("-ctgen_dmax", "Largest equivalent diameter (m)", "", o->dmax, &o->dmax, NULL));
  PetscCall(PetscOptionsReal("-ctgen_porosity", "Target internal porosity", "", o->porosity, &o->porosity, NULL));
  PetscCall(PetscOptionsReal("-ctgen_chamber_share", "Share of pore volume in chambers", "", o->chamber_share, &o->chamber_share, NULL));
  PetscCall(PetscOptionsReal("-ctgen_pore_rmin", "Smallest small-pore radius (m)", "", o->pore_rmin, &o->pore_rmin, NULL));
  PetscCall(PetscOptionsReal("-ctgen_pore_rmax", "Largest small-pore radius (m)", "", o->pore_rmax, &o->pore_rmax, NULL));
  PetscCall(PetscOptionsReal("-ctgen_chamber_rmin", "Smallest chamber radius (m)", "", o->chamber_rmin, &o->chamber_rmin, NULL));
  PetscCall(PetscOptionsReal("-ctgen_chamber_rmax", "Largest chamber radius (m)", "", o->chamber_rmax, &o->chamber_rmax, NULL));
  PetscCall(PetscOptionsReal("-ctgen_throat_radius", "Throat radius (m)", "", o->throat_r, &o->throat_r, NULL));
  PetscCall(PetscOptionsReal("-ctgen_gap", "Gap between bounding spheres (m)", "", o->gap, &o->gap, NULL));
  PetscCall(PetscOptionsReal("-ctgen_blur", "PSF sigma (voxels)", "", o->blur, &o->blur, NULL));
  PetscCall(PetscOptionsReal("-ctgen_noise", "Noise sigma (fraction of full scale)", "", o->noise, &o->noise, NULL));
  PetscBool chk = o->check_ranges ? PETSC_TRUE : PETSC_FALSE;
  PetscCall(PetscOptionsBool("-ctgen_check_ranges", "Redraw shapes until descriptors fall in the paper's ranges", "", chk, &chk, NULL));
  o->check_ranges = chk;
  PetscInt seed = (PetscInt)o->seed;
  PetscCall(PetscOptionsInt("-ctgen_seed", "Random seed", "", seed, &seed, NULL));
  o->seed = (unsigned long)seed;
  PetscOptionsEnd();
  PetscCheck(o->voxel > 0 && std::isfinite(o->voxel), PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-ctgen_voxel %g; the voxel size must be a positive length (m)", o->voxel);
  PetscCheck(o->noise >= 0 && o->blur >= 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-ctgen_noise %g -ctgen_blur %g: both must be >= 0", o->noise, o->blur);
  PetscCheck(o->porosity >= 0 && o->porosity < 0.6, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-ctgen_porosity %g; valid values are 0 <= porosity < 0.6", o->porosity);
  PetscFunctionReturn(0);
}

PetscErrorCode SynthWrite(const std::string &prefix, const Volume &grey, const Grid<std::uint16_t> *labels, const std::vector<SynthParticle> &truth,
                          const SynthOptions &o)
{
  PetscFunctionBegin;
  PetscCall(VolumeWriteRaw(prefix + ".json", grey, "uint16"));
  if (labels) {
    Volume L;
    L.n = labels->n;
    L.h = labels->h;
    PetscCallCXX(L.v = labels->v);
    PetscCall(VolumeWriteRaw(prefix + "_labels.json", L, "uint16"));
  }
  nlohmann::json j, arr = nlohmann::json::array();
  for (const auto &p : truth) {
    nlohmann::json q;
    q["label"]               = p.label;
    q["type"]                = p.type;
    q["center"]              = {p.center[0], p.center[1], p.center[2]};
    q["centroid"]            = {p.centroid[0], p.centroid[1], p.centroid[2]};
    q["quaternion_xyzw"]     = {p.quat[0], p.quat[1], p.quat[2], p.quat[3]};
    q["solid_volume"]        = p.solid_volume;
    q["apparent_volume"]     = p.apparent_volume;
    q["porosity"]            = p.porosity;
    q["equivalent_diameter"] = p.equivalent_diameter;
    q["envelope_a_yx"]       = p.a_yx;
    q["envelope_a_zx"]       = p.a_zx;
    q["envelope_sphericity"] = p.sphericity;
    q["envelope_roundness"]  = p.roundness;
    q["chambers"]            = p.chambers;
    q["throats"]             = p.throats;
    q["open_throats"]        = p.open_throats;
    q["small_pores"]         = p.pores;
    q["shape_attempts"]      = p.attempts;
    arr.push_back(q);
  }
  j["particles"]  = arr;
  j["voxel_size"] = grey.h;
  j["dims"]       = {grey.n[0], grey.n[1], grey.n[2]};
  j["grey"]       = {{"air", o.grey_air}, {"wall", o.grey_wall}, {"gel", o.grey_gel}, {"solid", o.grey_solid}, {"blur_sigma_voxels", o.blur}, {"noise_sigma", o.noise}};
  j["seed"]       = o.seed;
  j["note"]       = "solid/apparent volumes are the exact sums of the rendered partial-volume fractions; labels mark envelope fraction >= 0.5";
  PetscCall(WriteFileAtomic(PETSC_COMM_SELF, prefix + "_truth.json", j.dump(1) + "\n"));
  PetscFunctionReturn(0);
}

} // namespace reef
