// Viewer surfaces of shape templates: the zero level of the template's SDF, sampled on a
// grid round its bounding sphere and extracted by the geometry module's iso-surface code.
#include <reef/geom.hpp>
#include <reef/sim.hpp>

#include <cmath>

namespace reef {

PetscErrorCode ShapeSurfaceMesh(const ShapeTemplate &t, PetscInt cells, std::vector<double> *x, std::vector<std::uint32_t> *tri)
{
  PetscFunctionBegin;
  PetscCheck(t.sdf, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "Shape template %s (type %s) has no SDF to draw its surface from", t.name.c_str(), t.type.c_str());
  PetscCheck(t.bounding_radius > 0 && std::isfinite(t.bounding_radius), PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "Shape template %s has bounding radius %g", t.name.c_str(),
             t.bounding_radius);
  const double       R = t.bounding_radius, h = 2 * R / (double)cells;
  const std::int64_t n = (std::int64_t)cells + 5; // two cells of margin on each side
  const double       o[3] = {-R - 2 * h, -R - 2 * h, -R - 2 * h};
  const std::int64_t nn[3] = {n, n, n};
  std::vector<double> f;
  PetscCallCXX(f.resize((size_t)(n * n * n)));
  for (std::int64_t k = 0; k < n; ++k)
    for (std::int64_t j = 0; j < n; ++j)
      for (std::int64_t i = 0; i < n; ++i) {
        const double p[3] = {o[0] + h * i, o[1] + h * j, o[2] + h * k};
        const bool   edge = i == 0 || j == 0 || k == 0 || i == n - 1 || j == n - 1 || k == n - 1;
        const double v    = t.sdf(t, p, nullptr);
        f[(size_t)(i + n * (j + n * k))] = edge || !std::isfinite(v) ? -h : v; // the border is outside: the surface is closed
      }
  Mesh mesh;
  PetscCall(IsoSurface(f.data(), nn, o, h, 0.0, &mesh));
  *x   = std::move(mesh.x);
  *tri = std::move(mesh.tri);
  PetscFunctionReturn(0);
}

} // namespace reef
