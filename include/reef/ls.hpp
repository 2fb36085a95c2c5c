// Level-set shapes: a regular grid of signed distances (Phi > 0 inside),
// trilinear interpolation with its exact gradient (paper eq. 21-24), the
// surface projection of eq. 25, the builders and the mass properties.
//
// Everything the narrow phase touches per node (LSGrid::Eval, LSEval) is
// inline in this header so that IntrudeKernel<LSEval<T>> compiles to a
// straight loop. See docs/levelset.md for the method and its bounds.
#pragma once

#include <reef/geom.hpp>
#include <reef/shape.hpp>

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

namespace reef {

// Storage of the grid values. int8 keeps a narrow band of +-band around the
// zero level as 8-bit fixed point and falls back to a coarse float grid
// (every LS_COARSE_STRIDE-th node) where a cell leaves the band.
enum class LSPrecision : int { Double = 0, Float = 1, Int8 = 2 };
inline constexpr int LS_COARSE_STRIDE = 4;

template <class T>
struct LSGrid {
  int                n[3]      = {0, 0, 0}; // nodes per axis
  double             origin[3] = {0, 0, 0}; // position of node (0,0,0), body frame
  double             h = 0, inv_h = 0;      // node spacing and its inverse
  std::vector<T>     v;                     // values, index i + n0 (j + n1 k)
  double             scale = 1;             // value = v * scale (int8 only)
  double             err   = 0;             // bound on |stored value - exact distance| (quantisation)
  // Bound on |grad Phi_I| where Phi_I is not inside the shape (LSGridLipschitz): sqrt(3)
  // holds for the samples of any 1-Lipschitz field; grids of LSGeometryCreate carry their own.
  double             lip   = 1.7320508075688772;
  // A lower bound on -Phi_I over each face of the grid box (low x, high x, low y, ...;
  // LSGridFaceBounds): a point off the box gets its clearance without a lookup (OffBox).
  // 0: nothing known (the clearance is then the distance to the box).
  double             face_out[6] = {0, 0, 0, 0, 0, 0};
  // int8 only: coarse grid over the same box, used where the band saturates.
  std::shared_ptr<const LSGrid<float>> coarse;

  size_t   Index(int i, int j, int k) const { return (size_t)i + (size_t)n[0] * ((size_t)j + (size_t)n[1] * (size_t)k); }
  size_t   Size() const { return (size_t)n[0] * n[1] * n[2]; }
  double   At(size_t idx) const { return (double)v[idx] * scale; }
  size_t   Bytes() const { return v.size() * sizeof(T) + (coarse ? coarse->Bytes() : 0); }
  double   Max(int a) const { return origin[a] + (n[a] - 1) * h; }

  // Trilinear interpolant (eq. 21-24) and its exact gradient at p, which must lie in
  // the grid box. Returns false (int8) when a corner is saturated.
  // imax: n - 2 per axis, the last cell.
  bool Inside(const int imax[3], const double p[3], double *val, double g[3]) const
  {
    double f[3];
    int    c[3];
    for (int a = 0; a < 3; ++a) {
      const double u  = (p[a] - origin[a]) * inv_h;
      int          iu = (int)u;
      if (iu > imax[a]) iu = imax[a];
      if (iu < 0) iu = 0;
      c[a] = iu;
      f[a] = u - iu;
    }
    const size_t s1 = (size_t)n[0], s2 = (size_t)n[0] * n[1];
    const size_t i0 = Index(c[0], c[1], c[2]);
    const T      a000 = v[i0], a100 = v[i0 + 1], a010 = v[i0 + s1], a110 = v[i0 + s1 + 1];
    const T      a001 = v[i0 + s2], a101 = v[i0 + s2 + 1], a011 = v[i0 + s2 + s1], a111 = v[i0 + s2 + s1 + 1];
    if constexpr (std::is_integral_v<T>) {
      const int sat = 127;
      if (std::abs((int)a000) >= sat || std::abs((int)a100) >= sat || std::abs((int)a010) >= sat || std::abs((int)a110) >= sat ||
          std::abs((int)a001) >= sat || std::abs((int)a101) >= sat || std::abs((int)a011) >= sat || std::abs((int)a111) >= sat)
        return false;
    }
    const double x = f[0], y = f[1], z = f[2], X = 1 - x, Y = 1 - y, Z = 1 - z;
    const double c00 = X * a000 + x * a100, c10 = X * a010 + x * a110, c01 = X * a001 + x * a101, c11 = X * a011 + x * a111;
    const double c0 = Y * c00 + y * c10, c1 = Y * c01 + y * c11;
    *val            = scale * (Z * c0 + z * c1);
    const double sh = scale * inv_h;
    g[0] = sh * (Z * (Y * (a100 - a000) + y * (a110 - a010)) + z * (Y * (a101 - a001) + y * (a111 - a011)));
    g[1] = sh * (Z * (c10 - c00) + z * (c11 - c01));
    g[2] = sh * (c1 - c0);
    return true;
  }

  // The box of the grid nodes and the margin of the ball bounds, computed once by an
  // evaluator (LSEval) for all its lookups; the calls without it compute them each time.
  struct Box {
    double lo[3], hi[3], margin, lip, face[6];
    int    imax[3]; // n - 2: the last cell per axis
  };
  Box Bounds() const
  {
    Box b;
    for (int a = 0; a < 3; ++a) b.lo[a] = origin[a], b.hi[a] = Max(a), b.imax[a] = n[a] - 2;
    for (int f = 0; f < 6; ++f) b.face[f] = face_out[f];
    b.margin = MarginH(), b.lip = lip;
    return b;
  }
  // p off the box (most nodes a list tests lie beyond O's grid): true, and in *clear a
  // radius about p whose ball is outside, without a lookup. No point off the box is
  // inside (Phi(p) = Phi_I(q) - |p - q| < 0), so a segment from p to a point inside
  // enters the box through a face p lies beyond, at least s (p's distance to the box)
  // from p; on that face -Phi_I >= face_out (Phi_I there is a convex combination of the
  // face's nodes), so the segment runs on inside the box by at least FaceClear of it:
  // clearance s + the least FaceClear of those faces. Also ClearanceOf at the point
  // q, p moved onto the box, where Phi_I(q) <= -(the largest face_out of those faces);
  // the first is the larger unless p lies beyond faces whose bounds differ by over 2 s.
  static bool OffBox(const Box &b, const double p[3], double *clear)
  {
    double d2 = 0, m = 0, mlo = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
      if (p[a] < b.lo[a]) d2 += (b.lo[a] - p[a]) * (b.lo[a] - p[a]), m = std::max(m, b.face[2 * a]), mlo = std::min(mlo, b.face[2 * a]);
      else if (p[a] > b.hi[a]) d2 += (p[a] - b.hi[a]) * (p[a] - b.hi[a]), m = std::max(m, b.face[2 * a + 1]), mlo = std::min(mlo, b.face[2 * a + 1]);
    }
    if (!(d2 > 0)) return false;
    const double s = std::sqrt(d2);
    *clear         = std::max(ClearanceOf(b, -m, s), (s + FaceClear(b, mlo)) * (1 - 1e-9));
    return true;
  }
  // How far into the box a point stays outside from a place where -Phi_I >= f: the
  // two bounds of ClearanceOf with no move onto the box.
  static double FaceClear(const Box &b, double f) { return std::max(0.0, std::max(f / b.lip, f - b.margin)); }

  // Phi and grad Phi anywhere. Outside the grid box: Phi(proj p) - |p - proj p|,
  // negative because every boundary node is outside the shape (builders pad the box).
  // clear (if not null): OutsideRadius(p) from the same interpolation.
  double Eval(const double p[3], double g[3], double *clear = nullptr) const { return Eval(Bounds(), p, g, clear); }
#if defined(__GNUC__)
  __attribute__((always_inline)) // one per node in the narrow phase's loops: a call there costs more than its body's size saves
#endif
  double Eval(const Box &b, const double p[3], double g[3], double *clear = nullptr) const
  {
    double q[3];
    bool   out = false;
    for (int a = 0; a < 3; ++a) {
      q[a] = p[a] < b.lo[a] ? b.lo[a] : (p[a] > b.hi[a] ? b.hi[a] : p[a]);
      out |= q[a] != p[a];
    }
    double val;
    if (!Inside(b.imax, q, &val, g)) val = coarse->Eval(q, g);
    if (!out) { // in the box: no move onto it (the common case, without the square root)
      if (clear) *clear = ClearanceOf(b, val, 0.0);
      return val;
    }
    double e[3], d2 = 0;
    for (int a = 0; a < 3; ++a) e[a] = p[a] - q[a], d2 += e[a] * e[a];
    const double d = std::sqrt(d2);
    if (clear) *clear = ClearanceOf(b, val, d); // the interpolant at p moved onto the box, and that move
    for (int a = 0; a < 3; ++a)
      if (e[a] != 0) g[a] = -e[a] / d;
    return val - d;
  }

  // Ball (c, r) certainly outside the zero level of the interpolant. Two bounds:
  // |grad Phi_I| <= L (lip: sqrt(3) for any grid of a 1-Lipschitz field, each partial
  // being a mean of edge differences; a grid's own L is usually near 1), and
  // |Phi_I - phi| <= sqrt(3)/2 h + err (Phi_I is a convex combination of corner values
  // each within its distance of phi), hence
  // max_ball Phi_I <= Phi_I(c) + min(L r, r + sqrt(3) h + 2 err).
  // A centre off the box is first given OffBox's clearance (no lookup): a ball within
  // it is culled at once. Otherwise the centre is moved onto the box and r grown by the
  // move. *rc (if not null) gets a radius about c whose ball is outside: the larger of
  // OutsideRadius(c), from the same lookup, and OffBox's clearance (0 in the box).
  bool BallOutside(const double c[3], double r, double *rc = nullptr) const { return BallOutside(Bounds(), c, r, rc); }
  bool BallOutside(const Box &b, const double c[3], double r, double *rc = nullptr) const
  {
    double     off    = 0;
    const bool is_off = OffBox(b, c, &off);
    if (is_off && r < off) { // off the box and clear of the shape by the faces' bounds alone
      if (rc) *rc = off;
      return true;
    }
    double       q[3];
    const double d2 = ClampToBox(b, c, q);
    const double s = std::sqrt(d2), rr = r + s;
    double       g[3];
    const double val = Eval(b, q, g);
    if (rc) *rc = std::max(ClearanceOf(b, val, s), off); // off: 0 in the box
    const double m1 = b.lip * rr, m2 = rr + b.margin;
    return val + (m1 < m2 ? m1 : m2) < 0;
  }
  double MarginH() const { return 1.7320508075688772 * (coarse ? coarse->h : h) + 2 * err; }
  // q: c moved onto the grid box; returns |c - q|^2.
  static double ClampToBox(const Box &b, const double c[3], double q[3])
  {
    double d2 = 0;
    for (int a = 0; a < 3; ++a) {
      q[a] = c[a] < b.lo[a] ? b.lo[a] : (c[a] > b.hi[a] ? b.hi[a] : c[a]);
      d2 += (c[a] - q[a]) * (c[a] - q[a]);
    }
    return d2;
  }
  // The radius below which BallOutside(c, r) holds (0: none), from the same bound:
  // a node at c that moves by less than this is still outside.
  double OutsideRadius(const double c[3]) const { return OutsideRadius(Bounds(), c); }
  double OutsideRadius(const Box &b, const double c[3]) const
  {
    double       q[3];
    const double s = std::sqrt(ClampToBox(b, c, q));
    double       g[3];
    const double val = Eval(b, q, g);
    return ClearanceOf(b, val, s);
  }
  // val: the interpolant where c is moved onto the box, s: that move.
  static double ClearanceOf(const Box &b, double val, double s)
  {
    const double r2 = std::max(-val / b.lip, -val - b.margin) - s;
    return std::max(0.0, std::max(s, r2) * (1 - 1e-9));
  }
};

// A bound on |grad Phi_I| wherever the culls and clearances use it. In a cell each
// partial is a bilinear blend of its four edge differences, so |d_a Phi_I| is at most
// the largest of them over h, and |grad Phi_I| at most the norm of the three maxima.
// Only cells with a corner outside (< 0) count: a segment from a point outside to the
// first point where Phi_I = 0 runs through such cells alone, so Phi_I rises along it by
// at most L times its length -- which is all BallOutside and ClearanceOf need (a centre
// off the box is moved onto it first, and the box is convex). Cells deep inside, where
// the gradient turns at the medial axis, do not count. Raised by 1e-9 against rounding.
template <class T>
double LSGridLipschitz(const LSGrid<T> &g)
{
  const size_t s1 = (size_t)g.n[0], s2 = (size_t)g.n[0] * g.n[1];
  double       worst = 0;
  for (int k = 0; k + 1 < g.n[2]; ++k)
    for (int j = 0; j + 1 < g.n[1]; ++j)
      for (int i = 0; i + 1 < g.n[0]; ++i) {
        const size_t i0 = g.Index(i, j, k);
        const size_t c[8] = {i0, i0 + 1, i0 + s1, i0 + s1 + 1, i0 + s2, i0 + s2 + 1, i0 + s2 + s1, i0 + s2 + s1 + 1};
        double       v[8], m[3] = {0, 0, 0}, lo = 0;
        for (int e = 0; e < 8; ++e) v[e] = g.At(c[e]), lo = std::min(lo, v[e]);
        if (!(lo < 0)) continue;
        for (int e = 0; e < 8; ++e) {
          if (!(e & 1)) m[0] = std::max(m[0], std::fabs(v[e + 1] - v[e]));
          if (!(e & 2)) m[1] = std::max(m[1], std::fabs(v[e + 2] - v[e]));
          if (!(e & 4)) m[2] = std::max(m[2], std::fabs(v[e + 4] - v[e]));
        }
        worst = std::max(worst, m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
      }
  return std::sqrt(worst) * g.inv_h * (1 + 1e-9);
}

// face_out of a grid whose interpolant on a face of its box is a convex combination of
// the face's stored values (double, float): the least -value over each face's nodes,
// lowered by 1e-9 against the interpolation's rounding; 0 where a face has a value >= 0.
// (A bound per face cell kept 10 % more of the discharge's nodes from a lookup, and cost
// more in indexing than it saved.)
template <class T>
void LSGridFaceBounds(LSGrid<T> &g)
{
  for (int a = 0; a < 3; ++a)
    for (int side = 0; side < 2; ++side) {
      const int u = (a + 1) % 3, w = (a + 2) % 3;
      double    m = std::numeric_limits<double>::infinity();
      for (int ju = 0; ju < g.n[u]; ++ju)
        for (int jw = 0; jw < g.n[w]; ++jw) {
          int ijk[3];
          ijk[a] = side ? g.n[a] - 1 : 0, ijk[u] = ju, ijk[w] = jw;
          m = std::min(m, -g.At(g.Index(ijk[0], ijk[1], ijk[2])));
        }
      g.face_out[2 * a + side] = m > 0 && std::isfinite(m) ? m * (1 - 1e-9) : 0.0;
    }
}

// The geometry stored in ShapeTemplate::geometry for ShapeKind::LevelSet.
struct LSGeometry {
  LSPrecision precision = LSPrecision::Double;
  std::shared_ptr<const LSGrid<double>> gd;
  std::shared_ptr<const LSGrid<float>>  gf;
  std::shared_ptr<const LSGrid<int8_t>> gi;
  double Eval(const double p[3], double g[3]) const
  {
    switch (precision) {
    case LSPrecision::Float: return gf->Eval(p, g);
    case LSPrecision::Int8: return gi->Eval(p, g);
    default: return gd->Eval(p, g);
    }
  }
  size_t Bytes() const { return (gd ? gd->Bytes() : 0) + (gf ? gf->Bytes() : 0) + (gi ? gi->Bytes() : 0); }
};

template <class T>
const LSGrid<T> &LSGeometryGrid(const LSGeometry &g)
{
  if constexpr (std::is_same_v<T, double>) return *g.gd;
  else if constexpr (std::is_same_v<T, float>) return *g.gf;
  else return *g.gi;
}

// Surface projection (eq. 25), iterated: q <- q - Phi grad Phi / |grad Phi|^2.
// Returns |Phi| at the result.
template <class G>
double LSProject(const G &grid, const double p[3], double q[3], int iters = 4)
{
  q[0] = p[0], q[1] = p[1], q[2] = p[2];
  double phi = 0;
  for (int it = 0; it < iters; ++it) {
    double g[3];
    phi             = grid.Eval(q, g);
    const double g2 = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
    if (!(g2 > 0)) break;
    for (int a = 0; a < 3; ++a) q[a] -= phi * g[a] / g2;
  }
  return std::fabs(phi);
}

// ---- builders (src/shape/impls/ls) -----------------------------------------

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

// Exact analytic signed distances (> 0 inside), centred at the origin.
double LSDistSphere(const Vec3 &p, double R);
double LSDistBox(const Vec3 &p, const Vec3 &half);
double LSDistEllipsoid(const Vec3 &p, const Vec3 &axes);
// Superellipsoid inside-outside function F (< 1 inside), YADE's (epsE, epsN) order.
double LSSuperellipsoidF(const Vec3 &p, const Vec3 &r, double epsE, double epsN);

// Samples f on nodes origin + h (i, j, k).
PetscErrorCode LSGridSample(const std::function<double(const Vec3 &)> &f, const Vec3 &lo, const Vec3 &hi, double h, int pad, LSGrid<double> *g);

// Meshes are reef::Mesh (reef/geom.hpp); these give a vertex or a triangle's corner as a vector.
inline Vec3 MeshVertex(const Mesh &m, size_t i) { return Vec3(m.x[3 * i], m.x[3 * i + 1], m.x[3 * i + 2]); }
inline Vec3 MeshCorner(const Mesh &m, size_t t, int c) { return MeshVertex(m, m.tri[3 * t + c]); }
// Reads a particle surface (MeshRead) and checks it is closed (MeshCheckClosed), naming -shape_ls_file.
PetscErrorCode LSMeshRead(MPI_Comm comm, const std::string &path, Mesh *m);
// Exact signed distance to a closed mesh on a grid: exact in a band, closest-
// triangle propagation beyond, sign by ray parity along grid lines.
PetscErrorCode LSGridFromMesh(const Mesh &m, const Mat3 &Rot, const Vec3 &shift, double h, int pad, LSGrid<double> *g);
// Zero level of the grid as triangles (IsoSurface of src/geom, outward oriented).
// If label is non-null it receives, per triangle, the label of the outside node of its tetrahedron.
void LSMarchingTets(const LSGrid<double> &g, Mesh *m, const std::vector<int> *nodelabel = nullptr, std::vector<int> *trilabel = nullptr);
// Checks that a grid's values are finite and its size fits memory; `what` names the source.
PetscErrorCode LSGridCheck(const LSGrid<double> &g, const std::string &what);
// Exact signed Euclidean distance of a binary volume (Felzenszwalb-Huttenlocher),
// distances between voxel centres, surface at the mid-point: phi = (d_out - d_in)/2-corrected.
PetscErrorCode LSGridFromVoxels(const std::vector<uint8_t> &solid, const int n[3], double voxel, int pad, LSGrid<double> *g);
PetscErrorCode LSGridWrite(const std::string &path, const LSGrid<double> &g); // reefls grid file
// Resamples to spacing H >= h by averaging the fine values over each coarse node's cell.
PetscErrorCode LSGridResample(const LSGrid<double> &fine, double H, LSGrid<double> *coarse);

// Labels of the negative (outside) nodes: 0 positive, 1 exterior (connected to the
// grid boundary), 2,3,... closed voids. Returns the number of closed voids.
int LSLabelVoids(const LSGrid<double> &g, std::vector<int> *label);

struct LSMassProperties {
  double volume = 0, apparent_volume = 0, area = 0, void_area = 0;
  Vec3   centroid = Vec3::Zero();
  Mat3   inertia  = Mat3::Zero(); // about the centroid, per unit density
  Vec3   principal = Vec3::Zero(); // moments, sorted: x long (smallest moment) ... z short
  Mat3   axes = Mat3::Identity();  // columns: principal axes (right-handed)
  int    voids = 0;
};
// Sub-cell accurate: cut cells are integrated on sub x sub x sub points of the trilinear interpolant.
PetscErrorCode LSComputeMassProperties(const LSGrid<double> &g, int sub, LSMassProperties *mp);

enum class LSVoidNodes : int { All = 0, Open = 1, None = 2 };
struct LSNodeOptions {
  PetscInt    n = 6000;
  LSVoidNodes voids = LSVoidNodes::Open;
  PetscInt    per_cluster = 32;
  double      open_radius = 0; // closing radius that separates open pores from the outer surface (0: 0.15 d_eq)
  uint64_t    seed = 12345;
};
// Nodes spread evenly by area on the zero level, weights = area per node.
PetscErrorCode LSSurfaceNodes(const LSGrid<double> &g, const LSNodeOptions &opt, SurfaceNodes *nodes, double *carried_area);

// Everything a builder must say. Exactly one source is used.
struct LSBuildSpec {
  std::string from = "sphere"; // sphere|ellipsoid|superellipsoid|box|voxels|mesh|file
  double      radius = 0.0035;
  Vec3        axes = Vec3(0.0035, 0.0035, 0.0035);
  double      epsE = 1, epsN = 1;
  std::string file;
  double      spacing = 0;    // final spacing (0: from cells)
  PetscInt    cells = 20;     // cells across the smallest extent when spacing = 0
  double      voxel = 0;      // voxel size of -shape_ls_from voxels (m)
  double      build_spacing = 0; // spacing of the source grid before resampling (0: = spacing)
  LSPrecision precision = LSPrecision::Double;
  LSNodeOptions nodes;
  double      band = 4;       // int8: half-width of the band in cells
  // Voxel source given in code (tests): solid flags, dims.
  std::vector<uint8_t> vox;
  int         vox_n[3] = {0, 0, 0};
  // Hollow sphere helper: inner radius (> 0 makes a closed spherical void).
  double      hollow = 0;
  // Sources given in code: from "grid" (values of a grid, e.g. a shape-library entry) or
  // from "mesh" with mesh set (a closed surface, e.g. an SH shape's); name: the template's name.
  std::shared_ptr<const LSGrid<double>> grid;
  std::shared_ptr<const Mesh>           mesh;
  std::string                           name;
};
// Reads the -shape_ls_* options under prefix into spec, as -shape_type ls does.
PetscErrorCode LSBuildSpecFromOptions(MPI_Comm comm, const char prefix[], LSBuildSpec *spec);
// Builds a complete template in its principal frame (LSTemplateBuildParts, then LSTemplateFromParts).
PetscErrorCode LSTemplateCreate(MPI_Comm comm, const LSBuildSpec &spec, std::shared_ptr<ShapeTemplate> *t, LSMassProperties *mp = nullptr);
// What the costly part of a build makes (the template cache stores it, docs/shape-library.md):
// the final grid in double (origin at the centroid), its mass properties, bounding radius,
// surface nodes with their clusters and the area they carry. The storage precision and the
// int8 band are applied by LSTemplateFromParts, which is cheap and deterministic.
struct LSTemplateParts {
  LSGrid<double>   grid;
  LSMassProperties mp;
  double           bounding_radius = 0, carried = 0;
  SurfaceNodes     nodes;
};
PetscErrorCode LSTemplateBuildParts(MPI_Comm comm, const LSBuildSpec &spec, LSTemplateParts *parts);
// The template of parts: storage precision and band, name and from of spec.
PetscErrorCode LSTemplateFromParts(const LSBuildSpec &spec, const LSTemplateParts &parts, std::shared_ptr<ShapeTemplate> *t, LSMassProperties *mp = nullptr);
// Version of the LS build: raise it whenever a change to the build changes what it makes,
// so that cached templates of the old build are never served (src/rfsh/templatecache.cpp).
inline constexpr int LS_BUILD_VERSION = 1;
// Converts a double grid to the storage precision.
PetscErrorCode LSGeometryCreate(const LSGrid<double> &g, LSPrecision prec, double band, std::shared_ptr<LSGeometry> *geo);

PetscErrorCode ShapeCreate_LS(std::unique_ptr<Shape> *);

// Registration of the level-set type and kind (shape type, kernel, library type and
// builder, -shape_ls_file); ReefInitializePackage calls it.
PetscErrorCode ShapeLSRegisterAll();
// Shape-library entries as LS templates (-shape_library_as ls): the build spec of an
// entry (its grid; else the mesh a registered representation makes of it; else a
// sphere of its radius) and the builder.
struct ShapeLibraryEntry;
using LSLibraryMeshFn = PetscErrorCode (*)(const ShapeLibraryEntry &e, std::shared_ptr<Mesh> *mesh); // leaves *mesh null when it has none
PetscErrorCode LSRegisterLibraryMesh(const char rep[], LSLibraryMeshFn fn);
PetscErrorCode ShapeLibraryLSSpec(MPI_Comm comm, const char prefix[], const ShapeLibraryEntry &e, LSBuildSpec *sp);
PetscErrorCode ShapeLibraryBuild_LS(MPI_Comm comm, const char prefix[], const ShapeLibraryEntry &e, std::shared_ptr<ShapeTemplate> *t);

} // namespace reef
