// SH basis (paper eq. 15-17), Gauss-Legendre rules and the evaluator data:
// packed coefficients, recurrence constants, conservative bounds and the table.
#include "shimpl.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace reef {

SHCoeffs SHCoeffs::truncated(int N) const
{
  SHCoeffs c;
  c.degree = std::min(N, degree);
  c.a.assign(a.begin(), a.begin() + SHCount(c.degree));
  return c;
}

// Q_m^m = K_m^m (-1)^m (2m-1)!!, the value of K P / s^m at order m = n.
static double Qmm(int m)
{
  double q = 1.0 / std::sqrt(4 * M_PI);
  for (int k = 1; k <= m; ++k) q *= -std::sqrt((2.0 * k + 1) / (2.0 * k));
  return q;
}

void SHLegendre(int N, double x, double *P)
{
  const double s = std::sqrt(std::max(0.0, 1 - x * x));
  double       sm = 1; // s^m
  for (int m = 0; m <= N; ++m) {
    double q0 = Qmm(m);
    P[m * (m + 1) / 2 + m] = q0 * sm;
    if (m < N) {
      double q1 = std::sqrt(2.0 * m + 3) * x * q0;
      P[(m + 1) * (m + 2) / 2 + m] = q1 * sm;
      for (int n = m + 2; n <= N; ++n) {
        const double a = std::sqrt((4.0 * n * n - 1) / ((double)n * n - (double)m * m));
        const double b = std::sqrt(((n - 1.0) * (n - 1.0) - (double)m * m) / (4.0 * (n - 1.0) * (n - 1.0) - 1));
        const double q2 = a * (x * q1 - b * q0);
        P[n * (n + 1) / 2 + m] = q2 * sm;
        q0 = q1, q1 = q2;
      }
    }
    sm *= s;
  }
}

void SHBasis(int N, const double u[3], double *Y)
{
  double C = 1, S = 0;
  for (int m = 0; m <= N; ++m) {
    double q0 = Qmm(m), q1 = 0;
    for (int n = m; n <= N; ++n) {
      double q;
      if (n == m) q = q0;
      else if (n == m + 1) q = q1 = std::sqrt(2.0 * m + 3) * u[2] * q0;
      else {
        const double a = std::sqrt((4.0 * n * n - 1) / ((double)n * n - (double)m * m));
        const double b = std::sqrt(((n - 1.0) * (n - 1.0) - (double)m * m) / (4.0 * (n - 1.0) * (n - 1.0) - 1));
        q = a * (u[2] * q1 - b * q0);
        q0 = q1, q1 = q;
      }
      Y[SHIndex(n, m)] = q * C;
      if (m > 0) Y[SHIndex(n, -m)] = q * S;
    }
    const double Cp = C;
    C = Cp * u[0] - S * u[1], S = Cp * u[1] + S * u[0];
  }
}

void SHBasisAngles(int N, double theta, double phi, double *Y)
{
  double u[3];
  SHDirection(theta, phi, u);
  SHBasis(N, u, Y);
}

void GaussLegendre(int n, std::vector<double> &x, std::vector<double> &w)
{
  x.resize(n), w.resize(n);
  for (int i = 0; i < (n + 1) / 2; ++i) {
    double z = std::cos(M_PI * (i + 0.75) / (n + 0.5)), dp = 0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1, p1 = 0;
      for (int k = 1; k <= n; ++k) {
        const double p2 = p1;
        p1 = p0;
        p0 = ((2.0 * k - 1) * z * p1 - (k - 1.0) * p2) / k;
      }
      dp = n * (z * p0 - p1) / (z * z - 1);
      const double dz = p0 / dp;
      z -= dz;
      if (std::fabs(dz) < 1e-16) break;
    }
    x[i] = -z, x[n - 1 - i] = z;
    w[i] = w[n - 1 - i] = 2 / ((1 - z * z) * dp * dp);
  }
}

double SHRadialHessian(const SHGeometry &G, const double u[3], double gR[3], double H[9])
{
  const int     N = G.coeffs.degree;
  const double  x = u[2];
  const double *cc = G.cc.data(), *cs = G.cs.data(), *ra = G.ra.data(), *rab = G.rab.data();
  double        R = 0, gx = 0, gy = 0, gz = 0, hxx = 0, hxy = 0, hyy = 0, hxz = 0, hyz = 0, hzz = 0;
  double        C = 1, S = 0, C1 = 0, S1 = 0, C2 = 0, S2 = 0;
  for (int m = 0; m <= N; ++m) {
    const int o = G.off[m];
    double    q[3] = {G.qmm[m], 0, 0}, d[3] = {0, 0, 0}, e[3] = {0, 0, 0}; // n-2, n-1, n rolling: use index 0 as current
    double    a = cc[o] * q[0], b = cs[o] * q[0], ad = 0, bd = 0, ae = 0, be = 0;
    double    qm2 = 0, qm1 = q[0], dm2 = 0, dm1 = 0, em2 = 0, em1 = 0;
    for (int i = 1; i <= N - m; ++i) {
      double qn, dn, en;
      if (i == 1) qn = ra[o + 1] * x * qm1, dn = ra[o + 1] * qm1, en = 0;
      else {
        qn = ra[o + i] * x * qm1 - rab[o + i] * qm2;
        dn = ra[o + i] * (qm1 + x * dm1) - rab[o + i] * dm2;
        en = ra[o + i] * (2 * dm1 + x * em1) - rab[o + i] * em2;
      }
      a += cc[o + i] * qn, b += cs[o + i] * qn, ad += cc[o + i] * dn, bd += cs[o + i] * dn, ae += cc[o + i] * en, be += cs[o + i] * en;
      qm2 = qm1, qm1 = qn, dm2 = dm1, dm1 = dn, em2 = em1, em1 = en;
    }
    (void)d, (void)e;
    R += a * C + b * S;
    gz += ad * C + bd * S;
    hzz += ae * C + be * S;
    if (m > 0) {
      gx += m * (a * C1 + b * S1);
      gy += m * (b * C1 - a * S1);
      hxz += m * (ad * C1 + bd * S1);
      hyz += m * (bd * C1 - ad * S1);
    }
    if (m > 1) {
      const double mm = (double)m * (m - 1);
      hxx += mm * (a * C2 + b * S2);
      hxy += mm * (b * C2 - a * S2);
      hyy -= mm * (a * C2 + b * S2);
    }
    C2 = C1, S2 = S1, C1 = C, S1 = S;
    C = C1 * u[0] - S1 * u[1], S = C1 * u[1] + S1 * u[0];
  }
  gR[0] = gx, gR[1] = gy, gR[2] = gz;
  H[0] = hxx, H[1] = hxy, H[2] = hxz, H[3] = hxy, H[4] = hyy, H[5] = hyz, H[6] = hxz, H[7] = hyz, H[8] = hzz;
  return R;
}

size_t SHGeometry::Bytes() const
{
  return sizeof(SHGeometry) + sizeof(double) * (coeffs.a.size() + cc.size() + cs.size() + ra.size() + rab.size() + qmm.size()) + sizeof(float) * tab.size() +
         sizeof(int) * off.size();
}

PetscErrorCode SHGeometryCreate(const SHCoeffs &c, const double A[9], const double o[3], const SHGeometryOptions &opt, SHGeometry *G)
{
  PetscFunctionBegin;
  const int N = c.degree;
  PetscCheck(N >= 0 && (int)c.a.size() == SHCount(N), PETSC_COMM_SELF, PETSC_ERR_ARG_SIZ, "SH coefficients of degree %d need %d values, got %zu", N, SHCount(N),
             c.a.size());
  PetscCallCXX(G->coeffs = c);
  PetscCallCXX(G->off.assign(N + 2, 0));
  for (int m = 0; m <= N; ++m) G->off[m + 1] = G->off[m] + (N - m + 1);
  const int L = G->off[N + 1];
  PetscCallCXX(G->cc.assign(L, 0.0); G->cs.assign(L, 0.0); G->ra.assign(L, 0.0); G->rab.assign(L, 0.0); G->qmm.assign(N + 1, 0.0));
  for (int m = 0; m <= N; ++m) {
    G->qmm[m] = Qmm(m);
    for (int n = m; n <= N; ++n) {
      const int i = G->off[m] + n - m;
      G->cc[i] = c.a[SHIndex(n, m)];
      G->cs[i] = m > 0 ? c.a[SHIndex(n, -m)] : 0.0;
      if (n == m + 1) G->ra[i] = std::sqrt(2.0 * m + 3);
      else if (n >= m + 2) {
        const double a = std::sqrt((4.0 * n * n - 1) / ((double)n * n - (double)m * m));
        const double b = std::sqrt(((n - 1.0) * (n - 1.0) - (double)m * m) / (4.0 * (n - 1.0) * (n - 1.0) - 1));
        G->ra[i] = a, G->rab[i] = a * b;
      }
    }
  }
  // Affine map.
  G->affine = false;
  for (int k = 0; k < 9; ++k) G->A[k] = A ? A[k] : (k % 4 == 0 ? 1.0 : 0.0);
  for (int k = 0; k < 3; ++k) G->o[k] = o ? o[k] : 0.0;
  for (int k = 0; k < 9; ++k)
    if (G->A[k] != (k % 4 == 0 ? 1.0 : 0.0)) G->affine = true;
  Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> Am(G->A);
  const double det = Am.determinant();
  PetscCheck(std::isfinite(det) && std::fabs(det) > 1e-300, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "SH affine map is singular (det %g)", det);
  G->anorm = Am.norm();
  Eigen::Matrix<double, 3, 3, Eigen::RowMajor> Mi = Am.inverse();
  for (int k = 0; k < 9; ++k) G->Minv[k] = Mi.data()[k];

  // Lipschitz bound of r on the sphere (Cauchy-Schwarz with the addition theorem):
  // |grad_s r| <= sum_n ||b_n|| sqrt(n(n+1)(2n+1)/(4 pi)), b the orthonormal coefficients.
  G->lip = 0;
  for (int n = 1; n <= N; ++n) {
    double s2 = 0;
    for (int m = -n; m <= n; ++m) s2 += c.a[SHIndex(n, m)] * c.a[SHIndex(n, m)] * SHNorm2(m);
    G->lip += std::sqrt(s2) * std::sqrt(n * (n + 1.0) * (2.0 * n + 1) / (4 * M_PI));
  }
  // A bound of the covariant Hessian of r on the sphere, from the same argument:
  // |Hess_s Y_n| <= n(n+1) sqrt((2n+1)/(4 pi)) per unit coefficient norm, doubled for safety.
  double hess = 0;
  for (int n = 1; n <= N; ++n) {
    double s2 = 0;
    for (int m = -n; m <= n; ++m) s2 += c.a[SHIndex(n, m)] * c.a[SHIndex(n, m)] * SHNorm2(m);
    hess += 2 * std::sqrt(s2) * n * (n + 1.0) * std::sqrt((2.0 * n + 1) / (4 * M_PI));
  }
  // Bounds from a theta-phi grid with poles: every direction u lies within
  // h = (dtheta + dphi)/2 of a node u_s, so by Taylor's theorem
  //   r(u) <= r_s + |grad_s r(u_s)| h + hess h^2 / 2,
  //   |X(u) - X(u_s)| <= |M| ((|g_s| + r_s) h + (hess + 2 lip + rmax) h^2 / 2)
  // for X(u) = o + M r(u) u (whose second derivative is M (r'' u + 2 r' t + r u'')).
  const int nt = opt.bound_ntheta > 0 ? opt.bound_ntheta : std::max(128, 8 * N), np = 2 * nt;
  const double dth = M_PI / nt, dph = 2 * M_PI / np, h = 0.5 * (dth + dph);
  struct Sample { double r, g, X[3]; };
  std::vector<Sample> smp;
  smp.reserve((size_t)(nt + 1) * np);
  double rup = 0, gmax = 0, rmin = 1e300;
  for (int i = 0; i <= nt; ++i)
    for (int j = 0; j < (i == 0 || i == nt ? 1 : np); ++j) {
      double u[3], gR[3];
      SHDirection(i * dth, j * dph, u);
      Sample       sm;
      sm.r            = SHRadialExact(*G, u, gR);
      const double ug = u[0] * gR[0] + u[1] * gR[1] + u[2] * gR[2];
      const double gs[3] = {gR[0] - ug * u[0], gR[1] - ug * u[1], gR[2] - ug * u[2]};
      sm.g            = Norm3(gs);
      const double y[3] = {sm.r * u[0], sm.r * u[1], sm.r * u[2]};
      Mat3Vec(G->Minv, y, sm.X);
      for (int a = 0; a < 3; ++a) sm.X[a] += G->o[a];
      rmin = std::min(rmin, sm.r), rup = std::max(rup, sm.r + sm.g * h), gmax = std::max(gmax, sm.g);
      smp.push_back(sm);
    }
  PetscCheck(rmin > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "SH radius is not positive everywhere (min %g): the coefficients do not describe a star-shaped surface",
             rmin);
  G->rmax_fit = rup + 0.5 * hess * h * h;
  G->lip      = std::min(G->lip, gmax + hess * h);
  const double second = 0.5 * (hess + 2 * G->lip + G->rmax_fit) * h * h;
  double       rowM[3], mf = 0;
  for (int a = 0; a < 3; ++a) rowM[a] = Norm3(&G->Minv[3 * a]), mf += rowM[a] * rowM[a];
  mf = std::sqrt(mf);
  double xmax = 0, lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (const Sample &sm : smp) {
    const double d = (sm.g + sm.r) * h + second;
    xmax = std::max(xmax, Norm3(sm.X) + mf * d);
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], sm.X[a] - rowM[a] * d), hi[a] = std::max(hi[a], sm.X[a] + rowM[a] * d);
  }
  G->rbound = xmax;
  for (int a = 0; a < 3; ++a) G->lo[a] = lo[a], G->hi[a] = hi[a];

  // Cube-map table of r and its derivatives in the face coordinates, exact through the
  // Hessian of R, times the cell width per derivative: on face (k, s) the node (a, b) is the direction of v = s e_k + a e_k1 + b e_k2,
  // and f(v) = R(v/|v|) has, with u = v/|v|, P = I - u u^T and n = |v|,
  //   f_j = (P gR)_j / n,  f_jl = ((P H P)_jl - (P gR)_l u_j - (P gR)_j u_l - (u.gR) P_jl) / n^2.
  G->use_table = opt.table;
  G->tab.clear();
  G->nc = 0;
  if (opt.table) {
    PetscCheck(opt.table_ntheta >= 8, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "SH table needs at least 8 cells per pi, got %d", opt.table_ntheta);
    const int nc = (2 * opt.table_ntheta + 1) / 3, row = nc + 1;
    G->nc = nc, G->ch = 2.0 / nc, G->ich = 0.5 * nc;
    PetscCallCXX(G->tab.assign(4 * (size_t)6 * row * row, 0.0f));
    for (int f = 0; f < 6; ++f) {
      const int k = f / 2, k1 = (k + 1) % 3, k2 = (k + 2) % 3;
      for (int i = 0; i <= nc; ++i)
        for (int j = 0; j <= nc; ++j) {
          double v[3];
          v[k] = f % 2 ? -1 : 1, v[k1] = -1 + i * G->ch, v[k2] = -1 + j * G->ch;
          const double n = Norm3(v), u[3] = {v[0] / n, v[1] / n, v[2] / n};
          double       gR[3], H[9], p1[3], p2[3], Hp2[3];
          const double r  = SHRadialHessian(*G, u, gR, H);
          const double ug = u[0] * gR[0] + u[1] * gR[1] + u[2] * gR[2];
          for (int x = 0; x < 3; ++x) p1[x] = (x == k1) - u[k1] * u[x], p2[x] = (x == k2) - u[k2] * u[x]; // rows k1, k2 of P
          Mat3Vec(H, p2, Hp2);
          const double PHP = p1[0] * Hp2[0] + p1[1] * Hp2[1] + p1[2] * Hp2[2], Pg1 = gR[k1] - ug * u[k1], Pg2 = gR[k2] - ug * u[k2];
          const double h = G->ch; // derivatives per cell, as SHRadialTable's basis takes them
          float       *t = &G->tab[4 * (((size_t)f * row + i) * row + j)];
          t[0] = (float)r;
          t[1] = (float)(h * Pg1 / n);
          t[2] = (float)(h * Pg2 / n);
          t[3] = (float)(h * h * (PHP - Pg2 * u[k1] - Pg1 * u[k2] - ug * p1[k2]) / (n * n));
        }
    }
  }
  PetscFunctionReturn(0);
}

} // namespace reef
