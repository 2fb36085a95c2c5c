// Mass properties, surface area and principal curvatures of SH shapes by
// quadrature over the sphere of fit-space directions.
#include "shimpl.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace reef {

double SHSurfacePoint(const SHGeometry &G, const double u[3], double x[3], double nrm[3])
{
  double       gR[3], gs[3];
  const double r  = SHRadialExact(G, u, gR);
  const double ug = u[0] * gR[0] + u[1] * gR[1] + u[2] * gR[2];
  for (int k = 0; k < 3; ++k) gs[k] = gR[k] - ug * u[k];
  const double y[3] = {r * u[0], r * u[1], r * u[2]};
  Mat3Vec(G.Minv, y, x);
  for (int k = 0; k < 3; ++k) x[k] += G.o[k];
  // (M a) x (M b) = det(M) A^T (a x b) with a x b = r (r u - grad_s r) for the tangents of X = r u.
  const double v[3] = {r * u[0] - gs[0], r * u[1] - gs[1], r * u[2] - gs[2]};
  double       n[3];
  Mat3TVec(G.A, v, n);
  const double nn = Norm3(n);
  Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> Mi(G.Minv);
  const double detM = std::fabs(Mi.determinant());
  for (int k = 0; k < 3; ++k) nrm[k] = n[k] / nn;
  return detM * r * nn;
}

PetscErrorCode SHComputeMassProperties(const SHGeometry &G, int nq, SHMassProperties *mp)
{
  PetscFunctionBegin;
  const int N = G.coeffs.degree;
  if (nq <= 0) nq = std::max(48, 3 * N + 16);
  const int           np = 2 * nq;
  std::vector<double> gx, gw;
  PetscCallCXX(GaussLegendre(nq, gx, gw));
  double V = 0, m1[3] = {0, 0, 0}, m2[9] = {0}, area = 0;
  for (int i = 0; i < nq; ++i) {
    const double ct = gx[i], st = std::sqrt(1 - ct * ct), wq = gw[i] * 2 * M_PI / np;
    for (int j = 0; j < np; ++j) {
      const double ph = 2 * M_PI * j / np, u[3] = {st * std::cos(ph), st * std::sin(ph), ct};
      double       x[3], n[3];
      const double dA = SHSurfacePoint(G, u, x, n);
      double       gs[3];
      const double r = SHRadial(G, u, gs), r3 = r * r * r, r4 = r3 * r, r5 = r4 * r;
      V += wq * r3 / 3;
      for (int a = 0; a < 3; ++a) {
        m1[a] += wq * r4 / 4 * u[a];
        for (int b = 0; b < 3; ++b) m2[3 * a + b] += wq * r5 / 5 * u[a] * u[b];
      }
      area += wq * dA;
    }
  }
  // Map the fit-space moments to the body frame: x = o + M y, dV_x = |det M| dV_y.
  using M3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
  Eigen::Map<const M3> M(G.Minv);
  const double         det = std::fabs(M.determinant());
  Eigen::Vector3d      o(G.o[0], G.o[1], G.o[2]), y1(m1[0], m1[1], m1[2]);
  Eigen::Map<const M3> Y2(m2);
  const double         Vx = det * V;
  Eigen::Vector3d      c = (det * (o * V + M * y1)) / Vx;
  Eigen::Vector3d      d = o - c;
  Eigen::Matrix3d      J = det * (M * Y2 * M.transpose() + (M * y1) * d.transpose() + d * (M * y1).transpose() + d * d.transpose() * V);
  Eigen::Matrix3d      I = J.trace() * Eigen::Matrix3d::Identity() - J;
  mp->volume = Vx;
  for (int a = 0; a < 3; ++a) {
    mp->centroid[a] = c[a];
    for (int b = 0; b < 3; ++b) mp->inertia[3 * a + b] = I(a, b);
  }
  mp->area = area;
  PetscFunctionReturn(0);
}

void SHPrincipalCurvatures(const SHGeometry &G, const double u[3], double *k1, double *k2)
{
  // Implicit form G(y) = |y| - R(y/|y|) (> 0 outside) on the surface |y| = r, then F(x) = G(A (x - o)).
  double       gR[3], H[9];
  const double r = SHRadialHessian(G, u, gR, H);
  Eigen::Vector3d             U(u[0], u[1], u[2]), g(gR[0], gR[1], gR[2]);
  Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> Hm(H);
  const Eigen::Matrix3d       P  = Eigen::Matrix3d::Identity() - U * U.transpose();
  const Eigen::Vector3d       Pg = P * g;
  const Eigen::Matrix3d       HR = (P * Hm * P - U.dot(g) * P - U * Pg.transpose() - Pg * U.transpose()) / (r * r);
  const Eigen::Vector3d       gG = U - Pg / r;
  const Eigen::Matrix3d       HG = P / r - HR;
  Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> A(G.A);
  const Eigen::Vector3d       gF = A.transpose() * gG;
  const Eigen::Matrix3d       HF = A.transpose() * HG * A;
  const double                gn = gF.norm();
  const Eigen::Vector3d       n  = gF / gn;
  const Eigen::Matrix3d       Pn = Eigen::Matrix3d::Identity() - n * n.transpose();
  const Eigen::Matrix3d       W  = Pn * HF * Pn / gn;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(W);
  // Drop the eigenvector along the normal.
  int    drop = 0;
  double best = -1;
  for (int k = 0; k < 3; ++k) {
    const double al = std::fabs(es.eigenvectors().col(k).dot(n));
    if (al > best) best = al, drop = k;
  }
  double kk[2] = {0, 0};
  int    nk    = 0;
  for (int k = 0; k < 3; ++k)
    if (k != drop) kk[nk++] = es.eigenvalues()[k];
  *k1 = std::max(kk[0], kk[1]), *k2 = std::min(kk[0], kk[1]);
}

} // namespace reef
