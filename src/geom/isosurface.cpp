// Iso-surfaces by marching tetrahedra on the Freudenthal (Kuhn) split of each
// cube into six tetrahedra around its main diagonal. The split is the same in
// every cube, so neighbouring cubes agree on their shared faces and the surface
// is closed and free of the ambiguous cases of the 256-entry cube table. The one
// extractor of CT surfaces, level-set zero levels and their void labels.
#include <reef/geom.hpp>

#include <algorithm>
#include <climits>
#include <cmath>
#include <unordered_map>

namespace reef {

namespace {
// Corner c of a cube is at offset (c & 1, (c >> 1) & 1, (c >> 2) & 1).
const int TETS[6][4] = {{0, 1, 3, 7}, {0, 3, 2, 7}, {0, 2, 6, 7}, {0, 6, 4, 7}, {0, 4, 5, 7}, {0, 5, 1, 7}};
} // namespace

template <class T>
PetscErrorCode IsoSurface(const T *f, const std::int64_t n[3], const double origin[3], double h, double iso, Mesh *mesh, const int *nodelabel, std::vector<int> *trilabel)
{
  PetscFunctionBegin;
  mesh->x.clear();
  mesh->tri.clear();
  if (trilabel) trilabel->clear();
  const std::int64_t nx = n[0], ny = n[1], nz = n[2];
  if (nx < 2 || ny < 2 || nz < 2) PetscFunctionReturn(0);
  std::unordered_map<std::uint64_t, std::uint32_t> vid;
  PetscCallCXX(vid.reserve(1 << 16));
  const std::int64_t off[8] = {0, 1, nx, nx + 1, nx * ny, nx * ny + 1, nx * ny + nx, nx * ny + nx + 1};
  auto vertex = [&](std::int64_t g0, std::int64_t i, std::int64_t j, std::int64_t k, int ca, int cb) -> std::uint32_t {
    const std::int64_t  ga = g0 + off[ca], gb = g0 + off[cb];
    const std::uint64_t key = ((std::uint64_t)ga << 3) | (std::uint64_t)(cb ^ ca); // edges run from a lower to a higher corner
    auto                it  = vid.find(key);
    if (it != vid.end()) return it->second;
    const double        fa = f[ga], fb = f[gb];
    const double        t  = (fb != fa) ? (iso - fa) / (fb - fa) : 0.5;
    const std::uint32_t id = (std::uint32_t)mesh->nv();
    const int           ax[3] = {ca & 1, (ca >> 1) & 1, (ca >> 2) & 1}, bx[3] = {cb & 1, (cb >> 1) & 1, (cb >> 2) & 1};
    const std::int64_t  ijk[3] = {i, j, k};
    for (int a = 0; a < 3; ++a) mesh->x.push_back(origin[a] + (ijk[a] + ax[a] + t * (bx[a] - ax[a])) * h);
    vid.emplace(key, id);
    return id;
  };
  for (std::int64_t k = 0; k + 1 < nz; ++k)
    for (std::int64_t j = 0; j + 1 < ny; ++j)
      for (std::int64_t i = 0; i + 1 < nx; ++i) {
        const std::int64_t g0 = i + nx * (j + ny * k);
        double             val[8];
        int                nin = 0;
        for (int c = 0; c < 8; ++c) {
          val[c] = f[g0 + off[c]];
          nin += val[c] > iso;
        }
        if (nin == 0 || nin == 8) continue;
        for (const auto &T4 : TETS) {
          int in[4], out[4], ni = 0, no = 0;
          for (int q = 0; q < 4; ++q) {
            if (val[T4[q]] > iso) in[ni++] = T4[q];
            else out[no++] = T4[q];
          }
          if (ni == 0 || no == 0) continue;
          int lab = INT_MAX;
          if (nodelabel)
            for (int q = 0; q < no; ++q) lab = std::min(lab, nodelabel[g0 + off[out[q]]]);
          std::uint32_t tv[4];
          int           nt = 0;
          if (ni == 1) {
            for (int q = 0; q < 3; ++q) tv[q] = vertex(g0, i, j, k, std::min(in[0], out[q]), std::max(in[0], out[q]));
            nt = 1;
          } else if (ni == 3) {
            for (int q = 0; q < 3; ++q) tv[q] = vertex(g0, i, j, k, std::min(out[0], in[q]), std::max(out[0], in[q]));
            nt = 1;
          } else { // quad in0-out0, in0-out1, in1-out1, in1-out0
            tv[0] = vertex(g0, i, j, k, std::min(in[0], out[0]), std::max(in[0], out[0]));
            tv[1] = vertex(g0, i, j, k, std::min(in[0], out[1]), std::max(in[0], out[1]));
            tv[2] = vertex(g0, i, j, k, std::min(in[1], out[1]), std::max(in[1], out[1]));
            tv[3] = vertex(g0, i, j, k, std::min(in[1], out[0]), std::max(in[1], out[0]));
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
            for (int q = 0; q < 3; ++q) u[q] = pb[q] - pa[q], w[q] = pc[q] - pa[q];
            nrm[0] = u[1] * w[2] - u[2] * w[1];
            nrm[1] = u[2] * w[0] - u[0] * w[2];
            nrm[2] = u[0] * w[1] - u[1] * w[0];
            const double s = nrm[0] * (co[0] - ci[0]) + nrm[1] * (co[1] - ci[1]) + nrm[2] * (co[2] - ci[2]);
            if (s < 0) std::swap(b, c);
            if (a == b || b == c || a == c) continue;
            mesh->tri.insert(mesh->tri.end(), {a, b, c});
            if (trilabel) trilabel->push_back(nodelabel ? lab : 1);
          }
        }
      }
  PetscFunctionReturn(0);
}

template PetscErrorCode IsoSurface<float>(const float *, const std::int64_t[3], const double[3], double, double, Mesh *, const int *, std::vector<int> *);
template PetscErrorCode IsoSurface<double>(const double *, const std::int64_t[3], const double[3], double, double, Mesh *, const int *, std::vector<int> *);

PetscErrorCode MeshIsosurface(const Field &f, double iso, Mesh *mesh)
{
  PetscFunctionBegin;
  const std::int64_t n[3] = {f.n[0], f.n[1], f.n[2]};
  const double       o[3] = {(f.origin[0] + 0.5) * f.h, (f.origin[1] + 0.5) * f.h, (f.origin[2] + 0.5) * f.h};
  PetscCall(IsoSurface(f.v.data(), n, o, f.h, iso, mesh));
  PetscFunctionReturn(0);
}

} // namespace reef
