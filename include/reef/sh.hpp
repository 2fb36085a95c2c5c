// Spherical-harmonic (SH) particle shapes: basis, coefficients, fitting,
// mass properties and the inline evaluator used by the narrow phase.
//
// Basis (paper eq. 15-17). Coefficient k = n*n + n + m, |m| <= n <= N:
//   Y_n^m = K_n^|m| P_n^|m|(cos t) sin(|m| p)   (m < 0)
//   Y_n^0 = K_n^0   P_n^0(cos t)                (m = 0)
//   Y_n^m = K_n^m   P_n^m(cos t) cos(m p)       (m > 0)
//   K_n^m = sqrt((2n+1)(n-m)! / (4 pi (n+m)!)),  P_n^m with the (-1)^m phase of eq. 17.
// These functions are orthogonal on the unit sphere with <Y_n^0, Y_n^0> = 1 and
// <Y_n^m, Y_n^m> = 1/2 for m != 0 (the normalisation of eq. 16 is that of the
// complex harmonics; SHNorm2 gives the value, SHProject divides by it).
//
// Evaluation never forms factorials or trigonometric functions: with u the unit
// direction, K_n^m P_n^m(cos t) = Q_n^m(u_z) s^m (s = sin t) where Q_n^m is a
// polynomial obtained by a stable three-term recurrence, and
// s^m cos(m p) + i s^m sin(m p) = (u_x + i u_y)^m. So r(u) is a polynomial in
// the components of u, smooth through the poles, with an exact Cartesian gradient.
//
// Shape geometry. The surface is {x : y = A (x - o), |y| = r(y/|y|)}: an SH
// star-shaped surface in the "fit space" y, mapped to the body frame x by the
// affine map x = o + A^-1 y. A = I, o = 0 is the plain SH shape of eq. 20. A
// rotation puts the shape in its principal frame without refitting; a stretch
// is the shrinkage strategy of section 4.2 kept inside the shape. Because a ray
// from o in x maps to a ray from 0 in y, the mapped surface is star-shaped about
// o with radial function r_x(v) = r(w) / |A v|, w = A v / |A v|, and
//   Phi(x) = r_x((x-o)/|x-o|) - |x - o| = (r(w) - |y|) |x - o| / |y|
// is again a broad-sense SDF of the form of eq. 20: its level sets are radial
// offsets of the surface about o, nested and never intersecting, and
// dPhi/d|x-o| = -1 along every ray (docs/spherical-harmonics.md).
#pragma once

#include <reef/geom.hpp>
#include <reef/shape.hpp>

#include <array>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

namespace reef {

inline int SHIndex(int n, int m) { return n * n + n + m; }
inline int SHCount(int N) { return (N + 1) * (N + 1); }
// <Y_k, Y_k> on the unit sphere for the basis of eq. 16.
inline double SHNorm2(int m) { return m == 0 ? 1.0 : 0.5; }

// Coefficients a_n^m of eq. 15, ordered by k = n*n + n + m.
struct SHCoeffs {
  int                 degree = 0;
  std::vector<double> a;
  double              get(int n, int m) const { return a[SHIndex(n, m)]; }
  SHCoeffs            truncated(int N) const; // first (N+1)^2 coefficients
};

// All (N+1)^2 basis values at unit direction u (|u| = 1), in k order.
void SHBasis(int N, const double u[3], double *Y);
// Same from the angles of eq. 16 (theta polar, phi azimuth).
void SHBasisAngles(int N, double theta, double phi, double *Y);
// Normalised associated Legendre values K_n^m P_n^m(x), 0 <= m <= n <= N, at index n*(n+1)/2 + m.
void SHLegendre(int N, double x, double *P);

// Geometry of one SH template, everything the evaluator needs. Built by SHGeometryCreate.
struct SHGeometry {
  SHCoeffs coeffs;          // in the fit space y
  // Packed by order m for evaluation: column m holds n = m..N at off[m] + (n - m).
  std::vector<int>    off;
  std::vector<double> cc, cs;   // cos (m >= 0) and sin (m > 0) coefficients
  std::vector<double> ra, rab;  // Q_n = ra x Q_{n-1} - rab Q_{n-2}
  std::vector<double> qmm;      // Q_m^m (constants)
  // Affine map body frame -> fit space: y = A (x - o); Minv = A^-1 (row-major).
  bool   affine = false;
  double A[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, Minv[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, o[3] = {0, 0, 0};
  // Conservative bounds of the solid in the body frame: |x| <= rbound and lo <= x <= hi.
  double rbound = 0, lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  double rmax_fit = 0;  // bound of r in fit space
  double lip = 0;       // bound of |grad_s r| on the unit sphere (fit space)
  double anorm = 1;     // bound of the norm of A (Frobenius)
  // Optional table of r on a cube map (fit space), bicubic Hermite: face 2k + (u_k < 0)
  // holds the directions whose largest component is u_k, at gnomonic coordinates
  // a = u_{k+1} / |u_k|, b = u_{k+2} / |u_k| in [-1, 1] (indices mod 3).
  bool                use_table = false;
  int                 nc = 0;       // cells per face edge
  double              ch = 0, ich = 0; // cell width 2/nc in a and b, and its inverse
  std::vector<float>  tab;          // 6 faces x (nc+1)^2 nodes (a-major) x {r, ch r_a, ch r_b, ch^2 r_ab}, in float: half the misses
  size_t Bytes() const;
};

struct SHGeometryOptions {
  bool   table = false;
  int    table_ntheta = 96; // resolution as cells per pi of angle: the cube map has (2 ntheta + 1)/3 per face edge
  int    bound_ntheta = 0;  // grid for the bounds (0: automatic)
};

// Builds the evaluator data for coefficients c mapped by y = A (x - o) (A, o null: identity).
PetscErrorCode SHGeometryCreate(const SHCoeffs &c, const double A[9], const double o[3], const SHGeometryOptions &opt, SHGeometry *g);

// Sums over n of column m of the series at x = u_z: a, b (cos and sin parts) and
// their x-derivatives ad, bd, through Q_n = ra x Q_{n-1} - rab Q_{n-2}.
struct SHColumn {
  double a, b, ad, bd, q0, q1, d0, d1;
  void   Start(const SHGeometry &G, int m, double x)
  {
    const int o = G.off[m];
    q0 = G.qmm[m], d0 = 0, a = G.cc[o] * q0, b = G.cs[o] * q0, ad = 0, bd = 0, q1 = 0, d1 = 0;
    if (m < G.coeffs.degree) {
      q1 = G.ra[o + 1] * x * q0, d1 = G.ra[o + 1] * q0;
      a += G.cc[o + 1] * q1, b += G.cs[o + 1] * q1, ad += G.cc[o + 1] * d1, bd += G.cs[o + 1] * d1;
    }
  }
  // Term i >= 2 of the column whose packed coefficients start at c, s, r, rb.
  void Step(const double *c, const double *s, const double *r, const double *rb, int i, double x)
  {
    const double q2 = r[i] * x * q1 - rb[i] * q0;
    const double d2 = r[i] * (q1 + x * d1) - rb[i] * d0;
    a += c[i] * q2, b += s[i] * q2, ad += c[i] * d2, bd += s[i] * d2;
    q0 = q1, q1 = q2, d0 = d1, d1 = d2;
  }
};

// Radial function of the fit space at unit direction u: r and the Cartesian
// gradient of its polynomial extension R (not projected on the tangent plane).
// Columns m and m + 1 run side by side: each recurrence is a chain of dependent
// multiplications, and two independent chains keep the FPU busy where one would
// wait. Every column's arithmetic, and the order of the sums over m, are those of
// one column at a time, so the results are the same bit for bit.
inline double SHRadialExact(const SHGeometry &G, const double u[3], double gR[3])
{
  const int     N = G.coeffs.degree;
  const double  x = u[2], ux = u[0], uy = u[1];
  const double *cc = G.cc.data(), *cs = G.cs.data(), *ra = G.ra.data(), *rab = G.rab.data();
  double        R = 0, gx = 0, gy = 0, gz = 0;
  double        C = 1, S = 0, Cp = 0, Sp = 0; // (ux + i uy)^m and ^(m-1)
  auto add = [&](int m, const SHColumn &k) {
    R += k.a * C + k.b * S;
    gz += k.ad * C + k.bd * S;
    if (m > 0) {
      gx += m * (k.a * Cp + k.b * Sp);
      gy += m * (k.b * Cp - k.a * Sp);
    }
    Cp = C, Sp = S;
    C = Cp * ux - Sp * uy, S = Cp * uy + Sp * ux;
  };
  int m = 0;
  for (; m < N; m += 2) { // column m has terms i = 0..N-m, column m+1 one fewer
    SHColumn  p, q;
    const int op = G.off[m], oq = G.off[m + 1];
    p.Start(G, m, x), q.Start(G, m + 1, x);
    int i = 2;
    for (; i <= N - m - 1; ++i) p.Step(cc + op, cs + op, ra + op, rab + op, i, x), q.Step(cc + oq, cs + oq, ra + oq, rab + oq, i, x);
    if (i <= N - m) p.Step(cc + op, cs + op, ra + op, rab + op, i, x);
    add(m, p), add(m + 1, q);
  }
  if (m == N) {
    SHColumn p;
    p.Start(G, m, x);
    add(m, p);
  }
  gR[0] = gx, gR[1] = gy, gR[2] = gz;
  return R;
}

// Two doubles as one SSE2 register (GCC/Clang vector extension), from two floats of the table.
typedef double SHPair __attribute__((vector_size(16)));
typedef float  SHPairF __attribute__((vector_size(8)));
inline SHPair  SHLoadPair(const float *p)
{
  SHPairF v;
  __builtin_memcpy(&v, p, sizeof v);
  return __builtin_convertvector(v, SHPair);
}

// Tabulated radial function: r(u/|u|) and the gradient in u of that function (at a
// unit u, the tangential gradient), for any u != 0.
// The cube map needs no trigonometry, has no poles, and its coarsest spacing (2/nc
// rad at a face's centre) shrinks to half towards the edges. The face and the
// components are chosen with selects, not branches: a narrow phase draws
// directions at random, and a branch on them would be mispredicted most of the
// time. The gradient is that of F(w) = r(w_k1 / |w_k|, w_k2 / |w_k|), homogeneous of
// degree 0, hence tangential on the sphere and scaled by 1/|u| elsewhere. Kept out of
// line as the theta-phi table was, whose inlining into SHSdf slowed the series path
// (not remeasured for the cube map).
[[gnu::noinline]] inline double SHRadialTable(const SHGeometry &G, const double u[3], double gs[3])
{
  const double ax = std::fabs(u[0]), ay = std::fabs(u[1]), az = std::fabs(u[2]);
  const int    kx = (ax >= ay) & (ax >= az), ky = (1 - kx) & (ay >= az);
  const int    k = 2 - 2 * kx - ky, k1 = (0x9 >> 2 * k) & 3, k2 = (0x12 >> 2 * k) & 3; // (k+1)%3, (k+2)%3 from two-bit fields
  const double w = u[k], iw = 1 / std::fabs(w), a = u[k1] * iw, b = u[k2] * iw;
  const int    neg = std::signbit(w), nc = G.nc;
  const double ich = G.ich, fa = (a + 1) * ich, fb = (b + 1) * ich;
  int          i = (int)fa, j = (int)fb;
  i = i < nc ? i : nc - 1, j = j < nc ? j : nc - 1;
  // Hermite basis in cell units (the table holds its derivatives times the cell width):
  // values h and slopes e along b, T and D along a.
  const double t = fa - i, p = fb - j, t2 = t * t, t3 = t2 * t, p2 = p * p, p3 = p2 * p;
  const double h0 = 2 * p3 - 3 * p2 + 1, h1 = p3 - 2 * p2 + p, h2 = 3 * p2 - 2 * p3, h3 = p3 - p2;
  const double e0 = 6 * p2 - 6 * p, e1 = 3 * p2 - 4 * p + 1, e3 = 3 * p2 - 2 * p;
  const double T0 = 2 * t3 - 3 * t2 + 1, T1 = t3 - 2 * t2 + t, T2 = 3 * t2 - 2 * t3, T3 = t3 - t2;
  const double D0 = 6 * t2 - 6 * t, D1 = 3 * t2 - 4 * t + 1, D3 = 3 * t2 - 2 * t;
  const size_t row = (size_t)nc + 1, base = (size_t)(2 * k + neg) * row * row + (size_t)i * row + j;
  const float *n00 = &G.tab[4 * base], *n01 = n00 + 4, *n10 = n00 + 4 * row, *n11 = n10 + 4;
  // Along b at a-nodes i and i+1, in pairs (value, a-slope): f, and its b-slope g. A node
  // holds {r, r_a, r_b, r_ab}, so each pair is one load.
  const SHPair f0 = SHLoadPair(n00) * h0 + SHLoadPair(n00 + 2) * h1 + SHLoadPair(n01) * h2 + SHLoadPair(n01 + 2) * h3;
  const SHPair g0 = (SHLoadPair(n00) - SHLoadPair(n01)) * e0 + SHLoadPair(n00 + 2) * e1 + SHLoadPair(n01 + 2) * e3;
  const SHPair f1 = SHLoadPair(n10) * h0 + SHLoadPair(n10 + 2) * h1 + SHLoadPair(n11) * h2 + SHLoadPair(n11 + 2) * h3;
  const SHPair g1 = (SHLoadPair(n10) - SHLoadPair(n11)) * e0 + SHLoadPair(n10 + 2) * e1 + SHLoadPair(n11 + 2) * e3;
  // Along a: r from f, r_a from f's slopes, r_b from g (per cell, then per unit of a and b).
  const SHPair T01 = {T0, T1}, T23 = {T2, T3}, D01 = {D0, D1}, D23 = {-D0, D3};
  const SHPair vr = T01 * f0 + T23 * f1, va = D01 * f0 + D23 * f1, vb = T01 * g0 + T23 * g1;
  const double r = vr[0] + vr[1], ra = (va[0] + va[1]) * ich, rb = (vb[0] + vb[1]) * ich;
  double g[3];
  g[k1] = ra * iw, g[k2] = rb * iw, g[k] = (2 * neg - 1) * (ra * a + rb * b) * iw;
  gs[0] = g[0], gs[1] = g[1], gs[2] = g[2];
  return r;
}

// Radial function r(u) and its tangential gradient grad_s r (Cartesian, u . gs = 0).
inline double SHRadial(const SHGeometry &G, const double u[3], double gs[3])
{
  if (G.use_table) return SHRadialTable(G, u, gs);
  double       gR[3];
  const double r  = SHRadialExact(G, u, gR);
  const double ug = u[0] * gR[0] + u[1] * gR[1] + u[2] * gR[2];
  for (int k = 0; k < 3; ++k) gs[k] = gR[k] - ug * u[k];
  return r;
}

// r(y/|y|) at y, |y| = ry > 0: the table takes y itself (unless y is so short that
// 1/|y_k| would overflow, as SHSdf's centre test), the series its direction.
inline double SHRadiusAt(const SHGeometry &G, const double y[3], double ry)
{
  double gs[3];
  if (G.use_table && ry > 1e-300) return SHRadialTable(G, y, gs);
  const double u[3] = {y[0] / ry, y[1] / ry, y[2] / ry};
  return SHRadial(G, u, gs);
}

// Broad-sense SDF of the mapped SH shape (> 0 inside) and its gradient, body frame.
// ry, rad (if not null): |y| and the radius r(y/|y|) in the fit space (ry = 0 at o),
// from which SHEval::ClearanceOf gives the clearance without a second evaluation.
inline double SHSdf(const SHGeometry &G, const double p[3], double g[3], double *ry_out = nullptr, double *rad_out = nullptr)
{
  double q[3] = {p[0] - G.o[0], p[1] - G.o[1], p[2] - G.o[2]}, y[3];
  if (G.affine) {
    for (int a = 0; a < 3; ++a) y[a] = G.A[3 * a] * q[0] + G.A[3 * a + 1] * q[1] + G.A[3 * a + 2] * q[2];
  } else y[0] = q[0], y[1] = q[1], y[2] = q[2];
  const double ry = std::sqrt(y[0] * y[0] + y[1] * y[1] + y[2] * y[2]);
  if (!(ry > 1e-300)) { // the centre: Phi = r along +z, no direction
    const double u[3] = {0, 0, 1};
    double       gs[3];
    g[0] = g[1] = g[2] = 0;
    if (ry_out) *ry_out = 0;
    return SHRadial(G, u, gs);
  }
  double u[3], gy[3], r; // grad_y Phi_y = grad_s r / |y| - u
  if (G.use_table) {      // the cube map is homogeneous in y: it takes y itself, and its gradient there is grad_s r / |y|
    const double iry = 1 / ry;
    r                = SHRadialTable(G, y, gy);
    for (int a = 0; a < 3; ++a) u[a] = y[a] * iry, gy[a] -= u[a];
  } else {
    for (int a = 0; a < 3; ++a) u[a] = y[a] / ry;
    double gs[3];
    r = SHRadial(G, u, gs);
    for (int a = 0; a < 3; ++a) gy[a] = gs[a] / ry - u[a];
  }
  const double py = r - ry;
  if (ry_out) *ry_out = ry, *rad_out = r;
  if (!G.affine) {
    g[0] = gy[0], g[1] = gy[1], g[2] = gy[2];
    return py;
  }
  // Phi = Phi_y |q| / |y|; grad = f A^T gy + Phi_y (q/|q| / |y| - |q| A^T u / |y|^2)
  const double rq = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]), f = rq / ry;
  const double *A = G.A;
  for (int a = 0; a < 3; ++a) {
    const double Atg = A[a] * gy[0] + A[3 + a] * gy[1] + A[6 + a] * gy[2];
    const double Atu = A[a] * u[0] + A[3 + a] * u[1] + A[6 + a] * u[2];
    g[a] = f * Atg + py * (q[a] / (rq * ry) - f * Atu / ry);
  }
  return py * f;
}

// Surface projection (eq. 18-19 in the mapped form): the surface point on the ray from o through p.
inline void SHProjectToSurface(const SHGeometry &G, const double p[3], double xq[3])
{
  double q[3] = {p[0] - G.o[0], p[1] - G.o[1], p[2] - G.o[2]}, y[3];
  for (int a = 0; a < 3; ++a) y[a] = G.affine ? G.A[3 * a] * q[0] + G.A[3 * a + 1] * q[1] + G.A[3 * a + 2] * q[2] : q[a];
  double ry = std::sqrt(y[0] * y[0] + y[1] * y[1] + y[2] * y[2]);
  if (!(ry > 0)) { y[0] = 0, y[1] = 0, y[2] = 1, ry = 1, q[0] = 0, q[1] = 0, q[2] = 1; }
  const double u[3] = {y[0] / ry, y[1] / ry, y[2] / ry};
  double       gs[3];
  const double c = SHRadial(G, u, gs) / ry; // eq. 19 in the fit space; the map keeps ratios along a ray
  for (int a = 0; a < 3; ++a) xq[a] = G.o[a] + c * q[a];
}

// ---------------------------------------------------------------- mass and geometry
struct SHMassProperties {
  double volume = 0;
  double centroid[3] = {0, 0, 0};
  double inertia[9] = {0};  // inertia tensor about the centroid per unit density (m^5), body frame
  double area = 0;
};
// Gauss-Legendre in cos(theta) (nq points, 0: automatic) x uniform phi (2 nq).
PetscErrorCode SHComputeMassProperties(const SHGeometry &G, int nq, SHMassProperties *mp);
// Principal curvatures (k1 >= k2, > 0 where convex) at the surface point in fit-space direction u.
void SHPrincipalCurvatures(const SHGeometry &G, const double u[3], double *k1, double *k2);
// Surface point (body frame) and outward unit normal at fit-space direction u, and
// the body-frame area per unit solid angle of u.
double SHSurfacePoint(const SHGeometry &G, const double u[3], double x[3], double nrm[3]);
// Gauss-Legendre nodes and weights on [-1, 1].
void GaussLegendre(int n, std::vector<double> &x, std::vector<double> &w);

// ---------------------------------------------------------------- fitting
// Projection of a radial function sampled on a Gauss grid (continuous least squares).
// r(u) returns the radius along unit u, or a negative value when the ray has no
// single crossing (the callback counts such rays). nq: Gauss points in cos(theta).
struct SHRaySample {
  double r;       // radius of the outermost crossing
  int    crossings;
};
using SHRadialFn = std::function<SHRaySample(const double u[3])>;
struct SHFitReport {
  int    rays = 0, bad_rays = 0;  // rays that cross the surface more than once
  double worst_dir[3] = {0, 0, 0};
  double centre[3] = {0, 0, 0};   // the star centre used (input frame)
  double A[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}; // fit-space map y = A (x - centre), input frame
  double rms_residual = 0, max_residual = 0;  // radial, over the samples (m)
};
PetscErrorCode SHFitRadial(const SHRadialFn &r, int N, int nq, SHCoeffs *c, SHFitReport *rep);
// Least squares from surface points (voxel surfaces, point clouds), centre o.
// w: weights (null: solid-angle weights from angular binning). Detects points
// on several layers along a ray and fails with a message naming them.
PetscErrorCode SHFitPoints(const std::vector<double> &xyz, const double o[3], int N, SHCoeffs *c, SHFitReport *rep);

// Surface sources for the fit: reef::Mesh (reef/geom.hpp).
// Reads a closed mesh (MeshRead + MeshCheckClosed), naming -shape_sh_file in messages.
PetscErrorCode TriMeshRead(const std::string &path, Mesh *m); // .stl (ascii/binary), .ply, .obj, .off
// Volume, centroid and inertia of a closed mesh (divergence theorem), and its area.
void TriMeshMassProperties(const Mesh &m, SHMassProperties *mp);
// Radius of the ray from o along u against the mesh (counts crossings).
SHRaySample TriMeshRay(const Mesh &m, const double o[3], const double u[3]);
// Closed triangle mesh of the surface (body frame): an icosahedron subdivided `level` times,
// each vertex moved to the surface along its fit-space direction (the surface is star-shaped).
PetscErrorCode SHSurfaceMesh(const SHGeometry &G, int level, Mesh *m);
// Smallest radius r(u) over a dense set of directions (fit space): a negative or zero value
// means the coefficients do not describe a closed star-shaped surface.
double SHMinRadius(const SHGeometry &G, int ndir = 4000);
// Ray of an SDF (> 0 inside) from o, sphere tracing with step floor h, out to rmax.
SHRaySample SdfRay(const std::function<double(const double[3])> &phi, const double o[3], const double u[3], double rmax, double h);

// ---------------------------------------------------------------- template
struct SHTemplateOptions {
  int      degree = 10;
  int      nq = 0;           // fit quadrature (0: automatic)
  PetscInt nodes = 1000;
  PetscInt per_cluster = 16;
  double   shrink = 1;       // factor applied along the major axis before the fit (1: none, 0: automatic)
  SHGeometryOptions geom;
  std::string name = "sh";
};
// A surface to fit in its input frame: a radial function about centre o_in,
// and optionally a precomputed principal frame of the input (for the shrinkage).
struct SHSource {
  std::string what;  // for messages
  // Ray cast from an arbitrary centre; required.
  std::function<SHRaySample(const double o[3], const double u[3])> ray;
  double centre_guess[3] = {0, 0, 0};
  double extent = 1;       // a length of the particle's size (for centre search)
  bool   have_frame = false;
  double frame[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}; // columns: principal axes, major first
};
// Fits the source (finding a star centre), applies the shrinkage, moves to the
// principal frame (long x, intermediate y, short z) and builds the full template.
PetscErrorCode SHTemplateCreateFromSource(const SHSource &src, const SHTemplateOptions &opt, std::shared_ptr<ShapeTemplate> *t, SHFitReport *rep);
// Template from coefficients and their affine map (fit space -> body frame is
// moved to the principal frame unless keep_frame).
PetscErrorCode SHTemplateCreate(const SHCoeffs &c, const double A[9], const double o[3], const SHTemplateOptions &opt, bool keep_frame,
                                std::shared_ptr<ShapeTemplate> *t);
// Area-weighted surface nodes spread evenly by area.
PetscErrorCode SHSurfaceNodes(const SHGeometry &G, PetscInt n, double area, SurfaceNodes *nd);

// Coefficient files: CSV ("# key value" header, then n,m,a rows) and HDF5 shape library groups.
PetscErrorCode SHWriteCSV(const std::string &path, const SHGeometry &G, const std::string &name);
PetscErrorCode SHReadCSV(const std::string &path, SHCoeffs *c, double A[9], double o[3]);
PetscErrorCode SHWriteHDF5(const std::string &path, const ShapeTemplate &t, bool append);
PetscErrorCode SHReadHDF5(const std::string &path, const std::string &name, SHCoeffs *c, double A[9], double o[3]);
// The shape-library entry (type sh, coefficients, map, mass properties) of an SH template.
struct ShapeLibraryEntry;
PetscErrorCode SHLibraryEntry(const ShapeTemplate &t, ShapeLibraryEntry *e);

// Reads the -shape_sh_* options under prefix into opt, as -shape_type sh does.
PetscErrorCode SHTemplateOptionsFromOptions(MPI_Comm comm, const char prefix[], SHTemplateOptions *opt, PetscBool *degree_set = nullptr);

// Type setters of -shape_type sh (no-ops on shapes of another type), for drivers:
// the degree (as -shape_sh_degree given) and the surface node count. Called
// before SetUp; after ShapeSetFromOptions they take precedence over the options.
void ShapeSHSetDegree(Shape &shape, int degree);
void ShapeSHSetNodes(Shape &shape, PetscInt nodes);

PetscErrorCode ShapeCreate_SH(std::unique_ptr<Shape> *);

// Registration of the spherical-harmonic type and kind (shape type, kernel, library
// type and builder, -shape_sh_file); ReefInitializePackage calls it.
PetscErrorCode ShapeSHRegisterAll();
// Shape-library entries with SH coefficients: as SH templates (-shape_library_as sh),
// and the closed surface mesh of one (for an LS build of it, LSRegisterLibraryMesh).
struct ShapeLibraryEntry;
PetscErrorCode ShapeLibraryBuild_SH(MPI_Comm comm, const char prefix[], const ShapeLibraryEntry &e, std::shared_ptr<ShapeTemplate> *t);
PetscErrorCode SHLibraryEntryMesh(const ShapeLibraryEntry &e, std::shared_ptr<Mesh> *mesh);

} // namespace reef
