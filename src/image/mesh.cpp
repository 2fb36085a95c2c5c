// Iso-surfaces by marching tetrahedra on the Freudenthal (Kuhn) split of each
// cube into six tetrahedra around its main diagonal. The split is the same in
// every cube, so neighbouring cubes agree on their shared faces and the surface
// is closed and free of the ambiguous cases of the 256-entry cube table.
#include <reef/image.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <unordered_map>

namespace reef {

namespace {

// Corner c of a cube is at offset (c & 1, (c >> 1) & 1, (c >> 2) & 1).
const int TETS[6][4] = {{0, 1, 3, 7}, {0, 3, 2, 7}, {0, 2, 6, 7}, {0, 6, 4, 7}, {0, 4, 5, 7}, {0, 5, 1, 7}};

} // namespace

PetscErrorCode MeshIsosurface(const Field &f, double iso, Mesh *mesh)
{
  PetscFunctionBegin;
  mesh->x.clear();
  mesh->tri.clear();
  const std::int64_t nx = f.n[0], ny = f.n[1], nz = f.n[2];
  if (nx < 2 || ny < 2 || nz < 2) PetscFunctionReturn(0);
  std::unordered_map<std::uint64_t, std::uint32_t> vid;
  PetscCallCXX(vid.reserve(1 << 16));
  const std::int64_t off[8] = {0, 1, nx, nx + 1, nx * ny, nx * ny + 1, nx * ny + nx, nx * ny + nx + 1};
  auto vertex = [&](std::int64_t g0, int c0, std::int64_t i, std::int64_t j, std::int64_t k, int ca, int cb) -> std::uint32_t {
    const std::int64_t ga = g0 + off[ca], gb = g0 + off[cb];
    const std::uint64_t key = ((std::uint64_t)ga << 3) | (std::uint64_t)(cb ^ ca); // edges run from a lower to a higher corner
    auto it = vid.find(key);
    if (it != vid.end()) return it->second;
    const double fa = f.v[(size_t)ga], fb = f.v[(size_t)gb];
    const double t  = (fb != fa) ? (iso - fa) / (fb - fa) : 0.5;
    const std::uint32_t id = (std::uint32_t)mesh->nv();
    const int   ax[3] = {ca & 1, (ca >> 1) & 1, (ca >> 2) & 1}, bx[3] = {cb & 1, (cb >> 1) & 1, (cb >> 2) & 1};
    const std::int64_t ijk[3] = {i, j, k};
    for (int a = 0; a < 3; ++a) mesh->x.push_back((f.origin[a] + ijk[a] + ax[a] + t * (bx[a] - ax[a]) + 0.5) * f.h);
    vid.emplace(key, id);
    (void)c0;
    return id;
  };
  for (std::int64_t k = 0; k + 1 < nz; ++k)
    for (std::int64_t j = 0; j + 1 < ny; ++j)
      for (std::int64_t i = 0; i + 1 < nx; ++i) {
        const std::int64_t g0 = f.idx(i, j, k);
        double             val[8];
        int                nin = 0;
        for (int c = 0; c < 8; ++c) {
          val[c] = f.v[(size_t)(g0 + off[c])];
          nin += val[c] > iso;
        }
        if (nin == 0 || nin == 8) continue;
        for (const auto &T : TETS) {
          int in[4], out[4], ni = 0, no = 0;
          for (int q = 0; q < 4; ++q) {
            if (val[T[q]] > iso) in[ni++] = T[q];
            else out[no++] = T[q];
          }
          if (ni == 0 || no == 0) continue;
          std::uint32_t tv[4];
          int           nt = 0;
          if (ni == 1) {
            for (int q = 0; q < 3; ++q) tv[q] = vertex(g0, 0, i, j, k, std::min(in[0], out[q]), std::max(in[0], out[q]));
            nt = 1;
          } else if (ni == 3) {
            for (int q = 0; q < 3; ++q) tv[q] = vertex(g0, 0, i, j, k, std::min(out[0], in[q]), std::max(out[0], in[q]));
            nt = 1;
          } else { // quad in0-out0, in0-out1, in1-out1, in1-out0
            tv[0] = vertex(g0, 0, i, j, k, std::min(in[0], out[0]), std::max(in[0], out[0]));
            tv[1] = vertex(g0, 0, i, j, k, std::min(in[0], out[1]), std::max(in[0], out[1]));
            tv[2] = vertex(g0, 0, i, j, k, std::min(in[1], out[1]), std::max(in[1], out[1]));
            tv[3] = vertex(g0, 0, i, j, k, std::min(in[1], out[0]), std::max(in[1], out[0]));
            nt    = 2;
          }
          // Orientation: normal from the inside corners towards the outside ones.
          double ci[3] = {0, 0, 0}, co[3] = {0, 0, 0};
          for (int q = 0; q < ni; ++q)
            for (int a = 0; a < 3; ++a) ci[a] += ((in[q] >> a) & 1) / (double)ni;
          for (int q = 0; q < no; ++q)
            for (int a = 0; a < 3; ++a) co[a] += ((out[q] >> a) & 1) / (double)no;
          for (int t = 0; t < nt; ++t) {
            std::uint32_t a = tv[0], b = tv[t + 1], c = tv[t + 2];
            const double *pa = &mesh->x[3 * (size_t)a], *pb = &mesh->x[3 * (size_t)b], *pc = &mesh->x[3 * (size_t)c];
            double        u[3], w[3], nrm[3];
            for (int q = 0; q < 3; ++q) {
              u[q] = pb[q] - pa[q];
              w[q] = pc[q] - pa[q];
            }
            nrm[0] = u[1] * w[2] - u[2] * w[1];
            nrm[1] = u[2] * w[0] - u[0] * w[2];
            nrm[2] = u[0] * w[1] - u[1] * w[0];
            const double s = nrm[0] * (co[0] - ci[0]) + nrm[1] * (co[1] - ci[1]) + nrm[2] * (co[2] - ci[2]);
            if (s < 0) std::swap(b, c);
            if (a == b || b == c || a == c) continue;
            mesh->tri.push_back(a);
            mesh->tri.push_back(b);
            mesh->tri.push_back(c);
          }
        }
      }
  PetscFunctionReturn(0);
}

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

PetscErrorCode MeshWriteSTL(const std::string &path, const Mesh &m)
{
  PetscFunctionBegin;
  FILE *fp = std::fopen(path.c_str(), "wb");
  PetscCheck(fp, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "Cannot write STL %s", path.c_str());
  char hdr[80];
  std::memset(hdr, 0, sizeof(hdr));
  std::snprintf(hdr, sizeof(hdr), "ReefDEM CT surface (m)");
  std::fwrite(hdr, 1, 80, fp);
  std::uint32_t nt = (std::uint32_t)m.nt();
  std::fwrite(&nt, 4, 1, fp);
  bool ok = true;
  for (size_t t = 0; t < m.nt(); ++t) {
    float rec[12];
    const double *a = &m.x[3 * (size_t)m.tri[3 * t]], *b = &m.x[3 * (size_t)m.tri[3 * t + 1]], *c = &m.x[3 * (size_t)m.tri[3 * t + 2]];
    double        u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    double        n[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
    double        l    = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (int q = 0; q < 3; ++q) {
      rec[q]     = (float)(l > 0 ? n[q] / l : 0);
      rec[3 + q] = (float)a[q];
      rec[6 + q] = (float)b[q];
      rec[9 + q] = (float)c[q];
    }
    std::uint16_t attr = 0;
    ok = ok && std::fwrite(rec, 4, 12, fp) == 12 && std::fwrite(&attr, 2, 1, fp) == 1;
  }
  ok = (std::fclose(fp) == 0) && ok;
  PetscCheck(ok, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "Short write to %s", path.c_str());
  PetscFunctionReturn(0);
}

PetscErrorCode MeshWritePLY(const std::string &path, const Mesh &m)
{
  PetscFunctionBegin;
  FILE *fp = std::fopen(path.c_str(), "wb");
  PetscCheck(fp, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "Cannot write PLY %s", path.c_str());
  std::fprintf(fp, "ply\nformat binary_little_endian 1.0\ncomment ReefDEM CT surface, metres\nelement vertex %zu\nproperty float x\nproperty float y\nproperty float z\nelement face %zu\nproperty list uchar int vertex_indices\nend_header\n",
               m.nv(), m.nt());
  bool ok = true;
  for (size_t v = 0; v < m.nv(); ++v) {
    float p[3] = {(float)m.x[3 * v], (float)m.x[3 * v + 1], (float)m.x[3 * v + 2]};
    ok         = ok && std::fwrite(p, 4, 3, fp) == 3;
  }
  for (size_t t = 0; t < m.nt(); ++t) {
    unsigned char c    = 3;
    std::int32_t  q[3] = {(std::int32_t)m.tri[3 * t], (std::int32_t)m.tri[3 * t + 1], (std::int32_t)m.tri[3 * t + 2]};
    ok                 = ok && std::fwrite(&c, 1, 1, fp) == 1 && std::fwrite(q, 4, 3, fp) == 3;
  }
  ok = (std::fclose(fp) == 0) && ok;
  PetscCheck(ok, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "Short write to %s", path.c_str());
  PetscFunctionReturn(0);
}

} // namespace reef
