// Geometry shared by the CT pipeline, the level-set and SH shapes and the RF-SH
// generator: voxel grids, the one triangle-mesh type with its readers and
// writers (STL, PLY, OBJ, OFF), the exact Euclidean distance transform and the
// iso-surface extractor (marching tetrahedra).
#pragma once

#include <petscsys.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace reef {

using Index3 = std::array<std::int64_t, 3>;

// A box of voxels. origin is the index of voxel (0,0,0) in the parent volume
// (zero for a whole volume, the crop corner for a per-particle crop).
template <class T>
struct Grid {
  Index3         n{0, 0, 0};
  Index3         origin{0, 0, 0};
  double         h = 0; // voxel edge (m)
  std::vector<T> v;
  std::int64_t size() const { return n[0] * n[1] * n[2]; }
  std::int64_t idx(std::int64_t i, std::int64_t j, std::int64_t k) const { return i + n[0] * (j + n[1] * k); }
  void         resize(const Index3 &m, T fill = T())
  {
    n = m;
    v.assign((size_t)size(), fill);
  }
};

using Mask   = Grid<std::uint8_t>;
using Labels = Grid<std::uint32_t>;
using Field  = Grid<float>;

// ---------------------------------------------------------------- triangle meshes
// The one mesh type: shared vertices, triangles outward (counter-clockwise seen from outside).
struct Mesh {
  std::vector<double>        x;   // 3 per vertex (m)
  std::vector<std::uint32_t> tri; // 3 per triangle
  std::size_t nv() const { return x.size() / 3; }
  std::size_t nt() const { return tri.size() / 3; }
};
double MeshArea(const Mesh &mesh);
double MeshVolume(const Mesh &mesh); // divergence theorem; > 0 for outward orientation

// Reads .stl (ascii or binary), .ply (ascii or binary little-endian), .obj or .off; coincident
// STL vertices are merged. Every vertex must be finite and every index valid; `what` names the
// option or source in messages (e.g. "-shape_ls_file"). Empty files and files without triangles are refused.
PetscErrorCode MeshRead(const std::string &path, const std::string &what, Mesh *mesh);
// Closed: every edge is shared by exactly two triangles that traverse it in opposite directions.
// Returns the number of edges that are not (boundary or non-manifold) and one of them.
std::size_t MeshOpenEdges(const Mesh &mesh, std::uint32_t *ea = nullptr, std::uint32_t *eb = nullptr);
// Fails, naming path and what, unless the mesh is closed, consistently oriented and encloses a volume.
PetscErrorCode MeshCheckClosed(const Mesh &mesh, const std::string &path, const std::string &what);
// Writes by extension: .stl (binary), .ply (binary little-endian), .obj (ascii). Atomic (temporary file, rename).
PetscErrorCode MeshWrite(const std::string &path, const Mesh &mesh);
PetscErrorCode MeshWriteSTL(const std::string &path, const Mesh &mesh);
PetscErrorCode MeshWritePLY(const std::string &path, const Mesh &mesh);

// ---------------------------------------------------------------- distance transform
// Exact squared Euclidean distance (in voxels^2) from every voxel to the nearest voxel with
// m == target (Felzenszwalb-Huttenlocher 2012); voxels with m == target get 0. No target: 1e30.
PetscErrorCode SquaredEDT(const Mask &m, std::uint8_t target, std::vector<float> *d2);

// ---------------------------------------------------------------- iso-surfaces
// Iso-surface f = iso of nodal values (f > iso inside) by marching tetrahedra on the Freudenthal
// (Kuhn) split of each cell into six tetrahedra round its main diagonal: closed, no ambiguous cases,
// vertices shared between faces. Node (i,j,k) lies at origin + h (i, j, k) (m). If nodelabel is given,
// trilabel receives per triangle the smallest label among the outside nodes of its tetrahedron.
template <class T>
PetscErrorCode IsoSurface(const T *f, const std::int64_t n[3], const double origin[3], double h, double iso, Mesh *mesh, const int *nodelabel = nullptr,
                          std::vector<int> *trilabel = nullptr);
// The same on a voxel field: coordinates (origin + index + 0.5) * h, i.e. metres from the
// parent volume's first voxel corner.
PetscErrorCode MeshIsosurface(const Field &f, double iso, Mesh *mesh);

} // namespace reef
