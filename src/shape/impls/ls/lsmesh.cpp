// Triangle meshes for level sets: readers (STL, OBJ, PLY), the zero level of a
// grid by marching tetrahedra, and the exact signed distance of a closed mesh.
#include <reef/ls.hpp>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <unordered_map>

namespace reef {

double LSMesh::Area() const
{
  double a = 0;
  for (auto &f : t) a += 0.5 * (v[f[1]] - v[f[0]]).cross(v[f[2]] - v[f[0]]).norm();
  return a;
}
double LSMesh::Volume() const
{
  double s = 0;
  for (auto &f : t) s += v[f[0]].dot(v[f[1]].cross(v[f[2]])) / 6;
  return s;
}

// ---- readers -----------------------------------------------------------------

static PetscErrorCode ReadSTL(const std::string &path, LSMesh *m)
{
  PetscFunctionBegin;
  std::ifstream in(path, std::ios::binary);
  PetscCheck(in, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "Cannot open mesh file %s (-shape_ls_file)", path.c_str());
  std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  bool binary = true;
  if (all.size() >= 84) {
    uint32_t nt;
    std::memcpy(&nt, all.data() + 80, 4);
    binary = all.size() == 84 + 50 * (size_t)nt;
  }
  if (binary) {
    PetscCheck(all.size() >= 84, PETSC_COMM_SELF, PETSC_ERR_FILE_READ, "STL file %s is too short", path.c_str());
    uint32_t nt;
    std::memcpy(&nt, all.data() + 80, 4);
    for (uint32_t i = 0; i < nt; ++i) {
      float f[12];
      std::memcpy(f, all.data() + 84 + 50 * (size_t)i, 48);
      const int b = (int)m->v.size();
      for (int c = 0; c < 3; ++c) m->v.push_back(Vec3(f[3 + 3 * c], f[4 + 3 * c], f[5 + 3 * c]));
      m->t.push_back({b, b + 1, b + 2});
    }
  } else {
    std::istringstream ss(all);
    std::string        w;
    std::vector<Vec3>  tri;
    while (ss >> w) {
      if (w == "vertex") {
        Vec3 p;
        ss >> p[0] >> p[1] >> p[2];
        tri.push_back(p);
      } else if (w == "endfacet") {
        PetscCheck(tri.size() == 3, PETSC_COMM_SELF, PETSC_ERR_FILE_READ, "STL file %s: a facet with %zu vertices (3 expected)", path.c_str(), tri.size());
        const int b = (int)m->v.size();
        for (auto &p : tri) m->v.push_back(p);
        m->t.push_back({b, b + 1, b + 2});
        tri.clear();
      }
    }
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode ReadOBJ(const std::string &path, LSMesh *m)
{
  PetscFunctionBegin;
  std::ifstream in(path);
  PetscCheck(in, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "Cannot open mesh file %s (-shape_ls_file)", path.c_str());
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    std::string        w;
    if (!(ss >> w)) continue;
    if (w == "v") {
      Vec3 p;
      ss >> p[0] >> p[1] >> p[2];
      m->v.push_back(p);
    } else if (w == "f") {
      std::vector<int> ids;
      std::string      tok;
      while (ss >> tok) {
        int id = std::stoi(tok.substr(0, tok.find('/')));
        ids.push_back(id < 0 ? (int)m->v.size() + id : id - 1);
      }
      for (size_t c = 2; c < ids.size(); ++c) m->t.push_back({ids[0], ids[c - 1], ids[c]});
    }
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode ReadPLY(const std::string &path, LSMesh *m)
{
  PetscFunctionBegin;
  std::ifstream in(path, std::ios::binary);
  PetscCheck(in, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "Cannot open mesh file %s (-shape_ls_file)", path.c_str());
  std::string line, fmt;
  size_t      nv = 0, nf = 0;
  std::vector<std::string> vprops;
  std::string cnt_t = "uchar", idx_t = "int", cur;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ss(line);
    std::string        w;
    ss >> w;
    if (w == "format") ss >> fmt;
    else if (w == "element") {
      ss >> cur;
      if (cur == "vertex") ss >> nv;
      else if (cur == "face") ss >> nf;
    } else if (w == "property" && cur == "vertex") {
      std::string ty, nm;
      ss >> ty >> nm;
      vprops.push_back(ty + " " + nm);
    } else if (w == "property" && cur == "face") {
      std::string l;
      ss >> l >> cnt_t >> idx_t;
    } else if (w == "end_header") break;
  }
  PetscCheck(fmt == "ascii" || fmt == "binary_little_endian", PETSC_COMM_SELF, PETSC_ERR_SUP, "PLY file %s: format %s not supported (ascii, binary_little_endian)", path.c_str(),
             fmt.c_str());
  auto size_of = [](const std::string &t) -> int {
    if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
    if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
    if (t == "double" || t == "float64") return 8;
    return 4;
  };
  auto read_bin = [&](const std::string &t) -> double {
    char b[8];
    in.read(b, size_of(t));
    if (t == "float" || t == "float32") { float f; std::memcpy(&f, b, 4); return f; }
    if (t == "double" || t == "float64") { double f; std::memcpy(&f, b, 8); return f; }
    if (t == "uchar" || t == "uint8") return (unsigned char)b[0];
    if (t == "char" || t == "int8") return (signed char)b[0];
    if (t == "short" || t == "int16") { int16_t f; std::memcpy(&f, b, 2); return f; }
    if (t == "ushort" || t == "uint16") { uint16_t f; std::memcpy(&f, b, 2); return f; }
    if (t == "uint" || t == "uint32") { uint32_t f; std::memcpy(&f, b, 4); return f; }
    int32_t f; std::memcpy(&f, b, 4); return f;
  };
  for (size_t i = 0; i < nv; ++i) {
    Vec3 p = Vec3::Zero();
    for (size_t c = 0; c < vprops.size(); ++c) {
      const std::string ty = vprops[c].substr(0, vprops[c].find(' ')), nm = vprops[c].substr(vprops[c].find(' ') + 1);
      double            x;
      if (fmt == "ascii") in >> x;
      else x = read_bin(ty);
      if (nm == "x") p[0] = x;
      if (nm == "y") p[1] = x;
      if (nm == "z") p[2] = x;
    }
    m->v.push_back(p);
  }
  for (size_t i = 0; i < nf; ++i) {
    double c;
    if (fmt == "ascii") in >> c;
    else c = read_bin(cnt_t);
    std::vector<int> ids((size_t)c);
    for (auto &id : ids) {
      double x;
      if (fmt == "ascii") in >> x;
      else x = read_bin(idx_t);
      id = (int)x;
    }
    for (size_t k = 2; k < ids.size(); ++k) m->t.push_back({ids[0], ids[k - 1], ids[k]});
  }
  PetscCheck(in, PETSC_COMM_SELF, PETSC_ERR_FILE_READ, "PLY file %s ended early (%zu vertices, %zu faces announced)", path.c_str(), nv, nf);
  PetscFunctionReturn(0);
}

PetscErrorCode LSMeshRead(MPI_Comm comm, const std::string &path, LSMesh *m)
{
  PetscFunctionBegin;
  std::string ext = path.substr(path.find_last_of('.') + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  m->v.clear(), m->t.clear();
  if (ext == "stl") PetscCall(ReadSTL(path, m));
  else if (ext == "obj") PetscCall(ReadOBJ(path, m));
  else if (ext == "ply") PetscCall(ReadPLY(path, m));
  else SETERRQ(comm, PETSC_ERR_SUP, "-shape_ls_file %s: unknown mesh extension .%s; valid: .stl, .obj, .ply", path.c_str(), ext.c_str());
  PetscCheck(!m->t.empty(), comm, PETSC_ERR_FILE_READ, "-shape_ls_file %s holds no triangles", path.c_str());
  for (auto &f : m->t)
    for (int c = 0; c < 3; ++c)
      PetscCheck(f[c] >= 0 && f[c] < (int)m->v.size(), comm, PETSC_ERR_FILE_READ, "-shape_ls_file %s: vertex index %d out of range [0, %zu)", path.c_str(), f[c], m->v.size());
  PetscFunctionReturn(0);
}

// ---- marching tetrahedra ------------------------------------------------------

void LSMarchingTets(const LSGrid<double> &g, LSMesh *m, const std::vector<int> *nodelabel, std::vector<int> *trilabel)
{
  m->v.clear(), m->t.clear();
  if (trilabel) trilabel->clear();
  std::unordered_map<uint64_t, int> edge;
  const size_t                      s1 = g.n[0], s2 = (size_t)g.n[0] * g.n[1];
  static const int perm[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  auto vertex = [&](size_t a, size_t b, const Vec3 &pa, const Vec3 &pb, double fa, double fb) {
    const uint64_t key = a < b ? (uint64_t)a * g.Size() + b : (uint64_t)b * g.Size() + a;
    auto           it  = edge.find(key);
    if (it != edge.end()) return it->second;
    const double t = fa / (fa - fb);
    m->v.push_back(pa + t * (pb - pa));
    edge.emplace(key, (int)m->v.size() - 1);
    return (int)m->v.size() - 1;
  };
  for (int k = 0; k + 1 < g.n[2]; ++k)
    for (int j = 0; j + 1 < g.n[1]; ++j)
      for (int i = 0; i + 1 < g.n[0]; ++i) {
        const size_t i0 = g.Index(i, j, k);
        const size_t id[8] = {i0, i0 + 1, i0 + s1, i0 + s1 + 1, i0 + s2, i0 + s2 + 1, i0 + s2 + s1, i0 + s2 + s1 + 1};
        int          np    = 0;
        for (int c = 0; c < 8; ++c) np += g.v[id[c]] > 0;
        if (np == 0 || np == 8) continue;
        const Vec3 o(g.origin[0] + i * g.h, g.origin[1] + j * g.h, g.origin[2] + k * g.h);
        for (auto &pm : perm) {
          int tv[4] = {0, 1 << pm[0], (1 << pm[0]) | (1 << pm[1]), 7};
          size_t gid[4];
          Vec3   P[4];
          double f[4];
          bool   pos[4];
          int    npos = 0;
          for (int c = 0; c < 4; ++c) {
            gid[c] = id[tv[c]];
            P[c]   = o + g.h * Vec3(tv[c] & 1, (tv[c] >> 1) & 1, (tv[c] >> 2) & 1);
            f[c]   = g.v[gid[c]];
            pos[c] = f[c] > 0;
            npos += pos[c];
          }
          if (npos == 0 || npos == 4) continue;
          Vec3 cp = Vec3::Zero(), cn = Vec3::Zero();
          int  lab = std::numeric_limits<int>::max();
          for (int c = 0; c < 4; ++c) {
            if (pos[c]) cp += P[c] / npos;
            else {
              cn += P[c] / (4 - npos);
              if (nodelabel) lab = std::min(lab, (*nodelabel)[gid[c]]);
            }
          }
          auto emit = [&](int a, int b, int c) {
            std::array<int, 3> t = {a, b, c};
            const Vec3         n = (m->v[b] - m->v[a]).cross(m->v[c] - m->v[a]);
            if (n.dot(cn - cp) < 0) std::swap(t[1], t[2]);
            m->t.push_back(t);
            if (trilabel) trilabel->push_back(nodelabel ? lab : 1);
          };
          std::vector<int> vp, vn;
          for (int c = 0; c < 4; ++c) (pos[c] ? vp : vn).push_back(c);
          if (npos == 1 || npos == 3) {
            const int lone = npos == 1 ? vp[0] : vn[0];
            int       e[3], ne = 0;
            for (int c = 0; c < 4; ++c)
              if (c != lone) e[ne++] = vertex(gid[lone], gid[c], P[lone], P[c], f[lone], f[c]);
            emit(e[0], e[1], e[2]);
          } else {
            const int a = vertex(gid[vp[0]], gid[vn[0]], P[vp[0]], P[vn[0]], f[vp[0]], f[vn[0]]);
            const int b = vertex(gid[vp[0]], gid[vn[1]], P[vp[0]], P[vn[1]], f[vp[0]], f[vn[1]]);
            const int c = vertex(gid[vp[1]], gid[vn[1]], P[vp[1]], P[vn[1]], f[vp[1]], f[vn[1]]);
            const int d = vertex(gid[vp[1]], gid[vn[0]], P[vp[1]], P[vn[0]], f[vp[1]], f[vn[0]]);
            emit(a, b, c);
            emit(a, c, d);
          }
        }
      }
}

// ---- exact distance to a closed mesh -----------------------------------------

// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection 5.1.5).
static Vec3 ClosestOnTriangle(const Vec3 &p, const Vec3 &a, const Vec3 &b, const Vec3 &c)
{
  const Vec3   ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3   bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Vec3   cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  const double den = 1 / (va + vb + vc);
  return a + ab * (vb * den) + ac * (vc * den);
}

PetscErrorCode LSGridFromMesh(const LSMesh &m0, const Mat3 &Rot, const Vec3 &shift, double h, int pad, LSGrid<double> *g)
{
  PetscFunctionBegin;
  std::vector<Vec3> w(m0.v.size());
  Vec3              lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (size_t i = 0; i < w.size(); ++i) {
    w[i] = Rot.transpose() * (m0.v[i] - shift);
    lo   = lo.cwiseMin(w[i]), hi = hi.cwiseMax(w[i]);
  }
  PetscCall(LSGridSample([](const Vec3 &) { return 0.0; }, lo, hi, h, pad, g));
  const size_t        N = g->Size();
  std::vector<double> d(N, std::numeric_limits<double>::infinity());
  std::vector<int>    best(N, -1);
  auto node = [&](int i, int j, int k) { return Vec3(g->origin[0] + i * h, g->origin[1] + j * h, g->origin[2] + k * h); };
  auto tryt = [&](size_t id, const Vec3 &p, int t) {
    const auto  &f  = m0.t[t];
    const double dd = (ClosestOnTriangle(p, w[f[0]], w[f[1]], w[f[2]]) - p).norm();
    if (dd < d[id]) d[id] = dd, best[id] = t;
  };
  // 1. exact in a band of 1.5 cells around every triangle
  const double band = 1.5 * h;
  for (int t = 0; t < (int)m0.t.size(); ++t) {
    const auto &f = m0.t[t];
    Vec3        a = w[f[0]].cwiseMin(w[f[1]]).cwiseMin(w[f[2]]) - Vec3::Constant(band);
    Vec3        b = w[f[0]].cwiseMax(w[f[1]]).cwiseMax(w[f[2]]) + Vec3::Constant(band);
    int         l[3], u[3];
    for (int c = 0; c < 3; ++c) {
      l[c] = std::max(0, (int)std::ceil((a[c] - g->origin[c]) / h));
      u[c] = std::min(g->n[c] - 1, (int)std::floor((b[c] - g->origin[c]) / h));
    }
    for (int k = l[2]; k <= u[2]; ++k)
      for (int j = l[1]; j <= u[1]; ++j)
        for (int i = l[0]; i <= u[0]; ++i) tryt(g->Index(i, j, k), node(i, j, k), t);
  }
  // 2. closest-triangle propagation (fast sweeping in the 8 diagonal orders, twice)
  for (int round = 0; round < 2; ++round)
    for (int s = 0; s < 8; ++s) {
      const int di = s & 1 ? -1 : 1, dj = s & 2 ? -1 : 1, dk = s & 4 ? -1 : 1;
      for (int kk = 0; kk < g->n[2]; ++kk) {
        const int k = dk > 0 ? kk : g->n[2] - 1 - kk;
        for (int jj = 0; jj < g->n[1]; ++jj) {
          const int j = dj > 0 ? jj : g->n[1] - 1 - jj;
          for (int ii = 0; ii < g->n[0]; ++ii) {
            const int    i  = di > 0 ? ii : g->n[0] - 1 - ii;
            const size_t id = g->Index(i, j, k);
            const Vec3   p  = node(i, j, k);
            const int    nb[3][3] = {{i - di, j, k}, {i, j - dj, k}, {i, j, k - dk}};
            for (auto &q : nb) {
              if (q[0] < 0 || q[1] < 0 || q[2] < 0 || q[0] >= g->n[0] || q[1] >= g->n[1] || q[2] >= g->n[2]) continue;
              const int t = best[g->Index(q[0], q[1], q[2])];
              if (t >= 0 && t != best[id]) tryt(id, p, t);
            }
          }
        }
      }
    }
  // 3. sign by the parity of crossings along each x line (lines nudged off the
  //    grid by an irrational fraction of h so that no line hits an edge exactly)
  const double        ey = 0.7071067811865476e-7 * h, ez = 0.5772156649015329e-7 * h;
  std::vector<std::vector<double>> cross((size_t)g->n[1] * g->n[2]);
  for (const auto &f : m0.t) {
    const Vec3 &A = w[f[0]], &B = w[f[1]], &C = w[f[2]];
    const double ylo = std::min({A[1], B[1], C[1]}), yhi = std::max({A[1], B[1], C[1]});
    const double zlo = std::min({A[2], B[2], C[2]}), zhi = std::max({A[2], B[2], C[2]});
    const int    j0 = std::max(0, (int)std::ceil((ylo - ey - g->origin[1]) / h)), j1 = std::min(g->n[1] - 1, (int)std::floor((yhi - ey - g->origin[1]) / h));
    const int    k0 = std::max(0, (int)std::ceil((zlo - ez - g->origin[2]) / h)), k1 = std::min(g->n[2] - 1, (int)std::floor((zhi - ez - g->origin[2]) / h));
    const double det = (B[1] - A[1]) * (C[2] - A[2]) - (C[1] - A[1]) * (B[2] - A[2]);
    if (det == 0) continue;
    for (int k = k0; k <= k1; ++k)
      for (int j = j0; j <= j1; ++j) {
        const double y = g->origin[1] + j * h + ey, z = g->origin[2] + k * h + ez;
        const double u = ((y - A[1]) * (C[2] - A[2]) - (C[1] - A[1]) * (z - A[2])) / det;
        const double v = ((B[1] - A[1]) * (z - A[2]) - (y - A[1]) * (B[2] - A[2])) / det;
        if (u < 0 || v < 0 || u + v > 1) continue;
        cross[j + (size_t)g->n[1] * k].push_back(A[0] + u * (B[0] - A[0]) + v * (C[0] - A[0]));
      }
  }
  for (int k = 0; k < g->n[2]; ++k)
    for (int j = 0; j < g->n[1]; ++j) {
      auto &cx = cross[j + (size_t)g->n[1] * k];
      std::sort(cx.begin(), cx.end());
      size_t c = 0;
      for (int i = 0; i < g->n[0]; ++i) {
        const double x = g->origin[0] + i * h;
        while (c < cx.size() && cx[c] < x) ++c;
        const size_t id = g->Index(i, j, k);
        g->v[id]        = (c & 1) ? d[id] : -d[id];
      }
    }
  PetscFunctionReturn(0);
}

} // namespace reef
