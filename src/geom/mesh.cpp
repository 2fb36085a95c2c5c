// The one triangle-mesh type: readers (STL ascii/binary, PLY ascii/binary LE,
// OBJ, OFF) that refuse non-finite or dangling data, the closed-surface check,
// and writers (STL, PLY, OBJ), all atomic.
#include <reef/geom.hpp>
#include <reef/sys.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <unordered_map>

namespace reef {

double MeshArea(const Mesh &m)
{
  double A = 0;
  for (size_t t = 0; t < m.nt(); ++t) {
    const double *a = &m.x[3 * (size_t)m.tri[3 * t]], *b = &m.x[3 * (size_t)m.tri[3 * t + 1]], *c = &m.x[3 * (size_t)m.tri[3 * t + 2]];
    const double  u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const double  n[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
    A += 0.5 * std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  }
  return A;
}

double MeshVolume(const Mesh &m)
{
  double V = 0;
  for (size_t t = 0; t < m.nt(); ++t) {
    const double *a = &m.x[3 * (size_t)m.tri[3 * t]], *b = &m.x[3 * (size_t)m.tri[3 * t + 1]], *c = &m.x[3 * (size_t)m.tri[3 * t + 2]];
    V += a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0]);
  }
  return V / 6;
}

namespace {

// Vertices merged by exact coordinates (STL stores every triangle's corners).
struct Welder {
  Mesh                                 *m;
  std::map<std::array<double, 3>, std::uint32_t> ids;
  std::uint32_t Add(const double p[3])
  {
    const std::array<double, 3> k = {p[0], p[1], p[2]};
    auto                        it = ids.find(k);
    if (it != ids.end()) return it->second;
    const std::uint32_t id = (std::uint32_t)m->nv();
    m->x.insert(m->x.end(), p, p + 3);
    ids.emplace(k, id);
    return id;
  }
};

PetscErrorCode ReadSTL(const std::string &path, const std::string &what, Mesh *m)
{
  PetscFunctionBegin;
  std::ifstream in(path, std::ios::binary);
  PetscCheck(in, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "Cannot open mesh file %s (%s)", path.c_str(), what.c_str());
  std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  bool        binary = false;
  if (all.size() >= 84) {
    std::uint32_t nt;
    std::memcpy(&nt, all.data() + 80, 4);
    binary = all.size() == 84 + 50 * (size_t)nt;
  }
  PetscCheck(binary || all.compare(0, 5, "solid") == 0, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED,
             "Mesh file %s (%s) is neither binary STL (84-byte header + 50 bytes per triangle, %zu bytes here) nor ascii STL (starting \"solid\")", path.c_str(), what.c_str(),
             all.size());
  Welder w{m, {}};
  if (binary) {
    std::uint32_t nt;
    std::memcpy(&nt, all.data() + 80, 4);
    for (std::uint32_t t = 0; t < nt; ++t) {
      float f[9];
      std::memcpy(f, all.data() + 84 + 50 * (size_t)t + 12, 36);
      for (int c = 0; c < 3; ++c) {
        const double p[3] = {f[3 * c], f[3 * c + 1], f[3 * c + 2]};
        PetscCheck(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED,
                   "Mesh file %s (%s): triangle %u has a vertex that is not finite (%g, %g, %g)", path.c_str(), what.c_str(), t, p[0], p[1], p[2]);
        m->tri.push_back(w.Add(p));
      }
    }
  } else {
    std::istringstream ss(all);
    std::string        tok;
    int                nvert = 0;
    size_t             facet = 0;
    while (ss >> tok) {
      if (tok == "vertex") {
        std::string sx, sy, sz;
        ss >> sx >> sy >> sz;
        double p[3];
        char  *e0, *e1, *e2;
        p[0] = std::strtod(sx.c_str(), &e0), p[1] = std::strtod(sy.c_str(), &e1), p[2] = std::strtod(sz.c_str(), &e2);
        PetscCheck(!sx.empty() && !*e0 && !*e1 && !*e2 && std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED,
                   "Mesh file %s (%s): facet %zu has a vertex \"%s %s %s\" that is not three finite numbers", path.c_str(), what.c_str(), facet, sx.c_str(), sy.c_str(),
                   sz.c_str());
        m->tri.push_back(w.Add(p));
        ++nvert;
      } else if (tok == "endfacet") {
        PetscCheck(nvert == 3, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "Mesh file %s (%s): facet %zu has %d vertices (3 expected)", path.c_str(), what.c_str(), facet,
                   nvert);
        nvert = 0, ++facet;
      }
    }
    PetscCheck(m->tri.size() % 3 == 0, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "Mesh file %s (%s) ends inside a facet", path.c_str(), what.c_str());
  }
  PetscFunctionReturn(0);
}

PetscErrorCode ParseIndex(const std::string &tok, long nv, const std::string &path, const std::string &what, int line, std::uint32_t *id)
{
  PetscFunctionBegin;
  char      *end = nullptr;
  const long i   = std::strtol(tok.c_str(), &end, 10);
  PetscCheck(end != tok.c_str() && (*end == 0 || *end == '/'), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "Mesh file %s (%s), line %d: face index \"%s\" is not an integer",
             path.c_str(), what.c_str(), line, tok.c_str());
  const long k = i < 0 ? nv + i : i - 1;
  PetscCheck(k >= 0 && k < nv, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "Mesh file %s (%s), line %d: face refers to vertex %ld, but %ld vertices precede it", path.c_str(),
             what.c_str(), line, i, nv);
  *id = (std::uint32_t)k;
  PetscFunctionReturn(0);
}

PetscErrorCode ReadOBJ(const std::string &path, const std::string &what, Mesh *m)
{
  PetscFunctionBegin;
  std::ifstream in(path);
  PetscCheck(in, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "Cannot open mesh file %s (%s)", path.c_str(), what.c_str());
  std::string line;
  int         ln = 0;
  while (std::getline(in, line)) {
    ++ln;
    std::istringstream ss(line);
    std::string        w;
    if (!(ss >> w)) continue;
    if (w == "v") {
      double p[3];
      ss >> p[0] >> p[1] >> p[2];
      PetscCheck(!ss.fail() && std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED,
                 "Mesh file %s (%s), line %d: vertex \"%s\" is not three finite numbers", path.c_str(), what.c_str(), ln, line.c_str());
      m->x.insert(m->x.end(), p, p + 3);
    } else if (w == "f") {
      std::vector<std::uint32_t> ids;
      std::string                tok;
      while (ss >> tok) {
        std::uint32_t id;
        PetscCall(ParseIndex(tok, (long)m->nv(), path, what, ln, &id));
        ids.push_back(id);
      }
      PetscCheck(ids.size() >= 3, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "Mesh file %s (%s), line %d: a face needs 3 or more vertices", path.c_str(), what.c_str(), ln);
      for (size_t c = 2; c < ids.size(); ++c) m->tri.insert(m->tri.end(), {ids[0], ids[c - 1], ids[c]});
    }
  }
  PetscFunctionReturn(0);
}

PetscErrorCode ReadOFF(const std::string &path, const std::string &what, Mesh *m)
{
  PetscFunctionBegin;
  std::ifstream in(path);
  PetscCheck(in, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "Cannot open mesh file %s (%s)", path.c_str(), what.c_str());
  std::string hdr;
  in >> hdr;
  PetscCheck(hdr == "OFF", PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "Mesh file %s (%s) does not start with OFF", path.c_str(), what.c_str());
  long nv = -1, nf = -1, ne = 0;
  in >> nv >> nf >> ne;
  PetscCheck(in && nv >= 3 && nf >= 1 && nv < (1L << 31) && nf < (1L << 31), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED,
             "Mesh file %s (%s): header announces %ld vertices and %ld faces", path.c_str(), what.c_str(), nv, nf);
  m->x.resize(3 * (size_t)nv);
  for (auto &v : m->x) in >> v;
  for (long f = 0; f < nf && in; ++f) {
    int c = 0;
    in >> c;
    PetscCheck(in && c >= 3, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "Mesh file %s (%s): face %ld has %d vertices", path.c_str(), what.c_str(), f, c);
    std::vector<long> ids((size_t)c);
    for (auto &i : ids) {
      in >> i;
      PetscCheck(i >= 0 && i < nv, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "Mesh file %s (%s): face %ld refers to vertex %ld of %ld", path.c_str(), what.c_str(), f, i, nv);
    }
    for (int q = 2; q < c; ++q) m->tri.insert(m->tri.end(), {(std::uint32_t)ids[0], (std::uint32_t)ids[q - 1], (std::uint32_t)ids[q]});
  }
  PetscCheck(in, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "Mesh file %s (%s) ended before its %ld vertices and %ld faces", path.c_str(), what.c_str(), nv, nf);
  PetscFunctionReturn(0);
}

PetscErrorCode ReadPLY(const std::string &path, const std::string &what, Mesh *m)
{
  PetscFunctionBegin;
  std::ifstream in(path, std::ios::binary);
  PetscCheck(in, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "Cannot open mesh file %s (%s)", path.c_str(), what.c_str());
  std::string line, fmt, cur, cnt_t = "uchar", idx_t = "int";
  long        nv = 0, nf = 0;
  std::vector<std::pair<std::string, std::string>> vprops;
  std::getline(in, line);
  PetscCheck(line.rfind("ply", 0) == 0, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "Mesh file %s (%s) does not start with \"ply\"", path.c_str(), what.c_str());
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
      vprops.emplace_back(ty, nm);
    } else if (w == "property" && cur == "face") {
      std::string l;
      ss >> l >> cnt_t >> idx_t;
    } else if (w == "end_header") break;
  }
  PetscCheck(fmt == "ascii" || fmt == "binary_little_endian", PETSC_COMM_SELF, PETSC_ERR_SUP, "Mesh file %s (%s): PLY format \"%s\" not supported (ascii, binary_little_endian)",
             path.c_str(), what.c_str(), fmt.c_str());
  PetscCheck(nv >= 3 && nf >= 1 && nv < (1L << 31) && nf < (1L << 31), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "Mesh file %s (%s): header announces %ld vertices and %ld faces",
             path.c_str(), what.c_str(), nv, nf);
  auto size_of = [](const std::string &t) -> int {
    if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
    if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
    if (t == "double" || t == "float64") return 8;
    return 4;
  };
  auto read_bin = [&](const std::string &t) -> double {
    char b[8] = {0};
    in.read(b, size_of(t));
    if (t == "float" || t == "float32") { float f; std::memcpy(&f, b, 4); return f; }
    if (t == "double" || t == "float64") { double f; std::memcpy(&f, b, 8); return f; }
    if (t == "uchar" || t == "uint8") return (unsigned char)b[0];
    if (t == "char" || t == "int8") return (signed char)b[0];
    if (t == "short" || t == "int16") { std::int16_t f; std::memcpy(&f, b, 2); return f; }
    if (t == "ushort" || t == "uint16") { std::uint16_t f; std::memcpy(&f, b, 2); return f; }
    if (t == "uint" || t == "uint32") { std::uint32_t f; std::memcpy(&f, b, 4); return f; }
    std::int32_t f; std::memcpy(&f, b, 4); return f;
  };
  const bool ascii = fmt == "ascii";
  for (long i = 0; i < nv; ++i) {
    double p[3] = {0, 0, 0};
    for (auto &pr : vprops) {
      double x;
      if (ascii) in >> x;
      else x = read_bin(pr.first);
      if (pr.second == "x") p[0] = x;
      if (pr.second == "y") p[1] = x;
      if (pr.second == "z") p[2] = x;
    }
    PetscCheck(in, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "Mesh file %s (%s) ended at vertex %ld of %ld", path.c_str(), what.c_str(), i, nv);
    PetscCheck(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED,
               "Mesh file %s (%s): vertex %ld (%g, %g, %g) is not finite", path.c_str(), what.c_str(), i, p[0], p[1], p[2]);
    m->x.insert(m->x.end(), p, p + 3);
  }
  for (long i = 0; i < nf; ++i) {
    double c;
    if (ascii) in >> c;
    else c = read_bin(cnt_t);
    PetscCheck(in && c >= 3 && c < 1000, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "Mesh file %s (%s): face %ld has %g vertices (or the file ends there)", path.c_str(),
               what.c_str(), i, c);
    std::vector<std::uint32_t> ids((size_t)c);
    for (auto &id : ids) {
      double x;
      if (ascii) in >> x;
      else x = read_bin(idx_t);
      PetscCheck(in && x >= 0 && x < nv, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "Mesh file %s (%s): face %ld refers to vertex %g of %ld", path.c_str(), what.c_str(), i, x,
                 nv);
      id = (std::uint32_t)x;
    }
    for (size_t k = 2; k < ids.size(); ++k) m->tri.insert(m->tri.end(), {ids[0], ids[k - 1], ids[k]});
  }
  PetscFunctionReturn(0);
}

} // namespace

PetscErrorCode MeshRead(const std::string &path, const std::string &what, Mesh *m)
{
  PetscFunctionBegin;
  const size_t dot = path.find_last_of('.');
  std::string  ext = dot == std::string::npos ? "" : path.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  m->x.clear(), m->tri.clear();
  if (ext == "stl") PetscCall(ReadSTL(path, what, m));
  else if (ext == "obj") PetscCall(ReadOBJ(path, what, m));
  else if (ext == "ply") PetscCall(ReadPLY(path, what, m));
  else if (ext == "off") PetscCall(ReadOFF(path, what, m));
  else SETERRQ(PETSC_COMM_SELF, PETSC_ERR_SUP, "Mesh file %s (%s): unknown extension \".%s\"; valid: .stl, .ply, .obj, .off", path.c_str(), what.c_str(), ext.c_str());
  PetscCheck(m->nt() > 0, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "Mesh file %s (%s) holds no triangles", path.c_str(), what.c_str());
  for (double v : m->x)
    PetscCheck(std::isfinite(v), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "Mesh file %s (%s) has a vertex coordinate that is not finite", path.c_str(), what.c_str());
  for (auto id : m->tri)
    PetscCheck(id < m->nv(), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "Mesh file %s (%s): vertex index %u out of range [0, %zu)", path.c_str(), what.c_str(), id, m->nv());
  PetscFunctionReturn(0);
}

std::size_t MeshOpenEdges(const Mesh &m, std::uint32_t *ea, std::uint32_t *eb)
{
  // Directed edge a->b counts +1 for key (min, max) when a < b, +1 in a second counter otherwise:
  // a closed, consistently oriented surface has each undirected edge once in each direction.
  std::unordered_map<std::uint64_t, std::array<int, 2>> e;
  e.reserve(3 * m.nt());
  for (size_t t = 0; t < m.nt(); ++t)
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t a = m.tri[3 * t + c], b = m.tri[3 * t + (c + 1) % 3];
      if (a == b) continue;
      const std::uint64_t k = a < b ? ((std::uint64_t)a << 32 | b) : ((std::uint64_t)b << 32 | a);
      e[k][a < b ? 0 : 1]++;
    }
  std::size_t bad = 0;
  for (auto &kv : e)
    if (kv.second[0] != 1 || kv.second[1] != 1) {
      if (!bad && ea) *ea = (std::uint32_t)(kv.first >> 32), *eb = (std::uint32_t)(kv.first & 0xffffffffu);
      ++bad;
    }
  return bad;
}

PetscErrorCode MeshCheckClosed(const Mesh &m, const std::string &path, const std::string &what)
{
  PetscFunctionBegin;
  std::uint32_t   a = 0, b = 0;
  const std::size_t bad = MeshOpenEdges(m, &a, &b);
  PetscCheck(bad == 0, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG,
             "Mesh %s (%s) is open or not consistently oriented: %zu of its edges do not join exactly two triangles in opposite directions (e.g. the edge from "
             "(%g, %g, %g) to (%g, %g, %g)); a particle surface must be a closed, watertight mesh",
             path.c_str(), what.c_str(), bad, m.x[3 * (size_t)a], m.x[3 * (size_t)a + 1], m.x[3 * (size_t)a + 2], m.x[3 * (size_t)b], m.x[3 * (size_t)b + 1],
             m.x[3 * (size_t)b + 2]);
  const double V = MeshVolume(m);
  PetscCheck(std::fabs(V) > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "Mesh %s (%s) is closed but encloses no volume", path.c_str(), what.c_str());
  PetscFunctionReturn(0);
}

// ---- writers

PetscErrorCode MeshWriteSTL(const std::string &path, const Mesh &m)
{
  PetscFunctionBegin;
  std::string s(84 + 50 * m.nt(), '\0');
  std::snprintf(&s[0], 80, "ReefDEM surface (m)");
  s[std::strlen("ReefDEM surface (m)")] = ' ';
  const std::uint32_t nt = (std::uint32_t)m.nt();
  std::memcpy(&s[80], &nt, 4);
  for (size_t t = 0; t < m.nt(); ++t) {
    float         rec[12];
    const double *a = &m.x[3 * (size_t)m.tri[3 * t]], *b = &m.x[3 * (size_t)m.tri[3 * t + 1]], *c = &m.x[3 * (size_t)m.tri[3 * t + 2]];
    const double  u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const double  n[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
    const double  l    = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (int q = 0; q < 3; ++q) rec[q] = (float)(l > 0 ? n[q] / l : 0), rec[3 + q] = (float)a[q], rec[6 + q] = (float)b[q], rec[9 + q] = (float)c[q];
    std::memcpy(&s[84 + 50 * t], rec, 48);
  }
  PetscCall(WriteFileAtomic(PETSC_COMM_SELF, path, s));
  PetscFunctionReturn(0);
}

PetscErrorCode MeshWritePLY(const std::string &path, const Mesh &m)
{
  PetscFunctionBegin;
  char hdr[512];
  std::snprintf(hdr, sizeof hdr,
                "ply\nformat binary_little_endian 1.0\ncomment ReefDEM surface, metres\nelement vertex %zu\nproperty float x\nproperty float y\nproperty float z\nelement face "
                "%zu\nproperty list uchar int vertex_indices\nend_header\n",
                m.nv(), m.nt());
  std::string s(hdr);
  for (size_t v = 0; v < m.nv(); ++v) {
    const float p[3] = {(float)m.x[3 * v], (float)m.x[3 * v + 1], (float)m.x[3 * v + 2]};
    s.append(reinterpret_cast<const char *>(p), 12);
  }
  for (size_t t = 0; t < m.nt(); ++t) {
    const char         c    = 3;
    const std::int32_t q[3] = {(std::int32_t)m.tri[3 * t], (std::int32_t)m.tri[3 * t + 1], (std::int32_t)m.tri[3 * t + 2]};
    s.push_back(c);
    s.append(reinterpret_cast<const char *>(q), 12);
  }
  PetscCall(WriteFileAtomic(PETSC_COMM_SELF, path, s));
  PetscFunctionReturn(0);
}

static PetscErrorCode MeshWriteOBJ(const std::string &path, const Mesh &m)
{
  PetscFunctionBegin;
  std::ostringstream s;
  s.precision(9);
  s << "# ReefDEM surface, metres\n";
  for (size_t v = 0; v < m.nv(); ++v) s << "v " << m.x[3 * v] << ' ' << m.x[3 * v + 1] << ' ' << m.x[3 * v + 2] << '\n';
  for (size_t t = 0; t < m.nt(); ++t) s << "f " << m.tri[3 * t] + 1 << ' ' << m.tri[3 * t + 1] + 1 << ' ' << m.tri[3 * t + 2] + 1 << '\n';
  PetscCall(WriteFileAtomic(PETSC_COMM_SELF, path, s.str()));
  PetscFunctionReturn(0);
}

PetscErrorCode MeshWrite(const std::string &path, const Mesh &m)
{
  PetscFunctionBegin;
  const size_t dot = path.find_last_of('.');
  std::string  ext = dot == std::string::npos ? "" : path.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  if (ext == "stl") PetscCall(MeshWriteSTL(path, m));
  else if (ext == "ply") PetscCall(MeshWritePLY(path, m));
  else if (ext == "obj") PetscCall(MeshWriteOBJ(path, m));
  else SETERRQ(PETSC_COMM_SELF, PETSC_ERR_SUP, "Mesh %s: unknown extension \".%s\"; valid: .stl, .ply, .obj", path.c_str(), ext.c_str());
  PetscFunctionReturn(0);
}

} // namespace reef
