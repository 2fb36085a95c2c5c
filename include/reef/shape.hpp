// Shape: particle geometry behind one signed-distance interface.
//
// A Shape object is created from the options database (-shape_type sphere|ls|sh)
// and, at SetUp(), builds an immutable ShapeTemplate in its principal frame:
// the SDF evaluator data, mass properties and area-weighted surface nodes.
// Thousands of particles share one template through ShapeLibrary.
#pragma once

#include <reef/sys.hpp>

#include <Eigen/Dense>
#include <memory>
#include <string>
#include <vector>

namespace reef {

inline constexpr const char *SHAPE_SPHERE = "sphere";
inline constexpr const char *SHAPE_LS     = "ls";
inline constexpr const char *SHAPE_SH     = "sh";

// A kind is the SDF family of a template: it selects the narrow-phase kernel (one
// instantiation per kind) and what the pair pipeline may assume of it. The set is
// open: a kind registers its operations from its own folder (ShapeKindRegister in
// reef/private/narrowphase.hpp) and gets an id. The ids named here are the built-in
// kinds'; Plane is a wall as the SDF owner of a wall pair (no particle has it).
enum class ShapeKind : int { Sphere = 0, LevelSet = 1, Harmonic = 2, Plane = 3 };
// Whether the kind's SDF ignores orientation (a ball), as its registration says.
bool ShapeKindIsotropic(ShapeKind kind);

// A group of consecutive surface nodes with a bounding sphere (body frame), so
// that a group lying outside the other particle is skipped without touching its nodes.
struct NodeCluster {
  PetscInt begin = 0, end = 0; // node range [begin, end)
  double   c[3]  = {0, 0, 0};  // centre of the bounding sphere
  double   r     = 0;          // radius of the bounding sphere
};

// Surface nodes in the template's principal frame, structure of arrays.
// Nodes are ordered cluster by cluster; w[i] is the area the node stands for,
// so that the sum of w is the area of the contact-carrying surface.
struct SurfaceNodes {
  std::vector<double>      x, y, z, w;
  // The same values interleaved, x y z w per node, made with the clusters
  // (SurfaceNodesCluster; the narrow phase reaches nodes through clusters only): a list
  // evaluates a few scattered nodes per step, one cache line each instead of three.
  std::vector<double>      xyzw;
  std::vector<NodeCluster> clusters;
  double rho = 0; // max over clusters of |c| + r: no node lies farther from the centroid (SurfaceNodesCluster)
  PetscInt size() const { return (PetscInt)x.size(); }
};

// Immutable geometry shared by every particle made from it.
struct ShapeTemplate {
  ShapeKind   kind = ShapeKind::Sphere;
  std::string type;                      // registered type name ("sphere", "ls", ...)
  std::string name;                      // user-facing name (library group, file)
  double      volume = 0;                // solid volume, internal voids excluded (m^3)
  double      apparent_volume = 0;       // volume with voids filled (m^3)
  Eigen::Vector3d inertia = Eigen::Vector3d::Zero(); // principal moments per unit density (m^5)
  double      bounding_radius = 0;       // max distance from the centroid to the surface (m)
  double      equivalent_diameter = 0;   // (6 V / pi)^(1/3), V the solid volume (m)
  double      surface_area = 0;          // area of all zero-level surfaces (m^2)
  double      contact_area = 0;          // area carried by the surface nodes (m^2)
  SurfaceNodes nodes;
  // The kind's evaluator data (e.g. reef::SphereGeometry, the LS grid, SH coefficients).
  // Hot loops cast it once per bucket of pairs to the concrete type.
  std::shared_ptr<const void> geometry;
  // Cold-path SDF (tests, generators, output): value > 0 inside; gradient in g if non-null.
  double (*sdf)(const ShapeTemplate &, const double p[3], double g[3]) = nullptr;
  // A lattice on whose points the cold-path SDF is exact (LS: its grid nodes, where
  // the stored values are; spacing 0: none), for fits that must not see an interpolant's error.
  double      sdf_lattice_h = 0;
  double      sdf_lattice_origin[3] = {0, 0, 0};
  int         sdf_lattice_n[3] = {0, 0, 0}; // points per axis
  // Memory held by the geometry (bytes), reported by view.
  size_t geometry_bytes = 0;
};

class Shape : public Object {
public:
  virtual PetscErrorCode SetUp() = 0; // builds the template
  // Prints type, mass properties, node count and geometry memory; types add their own lines.
  PetscErrorCode View(PetscViewer) const override;
  // Valid after SetUp().
  std::shared_ptr<const ShapeTemplate> Template() const { return template_; }

protected:
  std::shared_ptr<ShapeTemplate> template_;
};

using ShapeCreateFn = PetscErrorCode (*)(std::unique_ptr<Shape> *);
PetscErrorCode ShapeRegister(const char name[], ShapeCreateFn create);
// Reads -shape_type (default sphere) under prefix and the type's options.
PetscErrorCode ShapeCreate(MPI_Comm comm, const char prefix[], std::unique_ptr<Shape> *shape);
// Same with the type given in code (option -shape_type still overrides).
PetscErrorCode ShapeCreateFromType(MPI_Comm comm, const char prefix[], const char type[], std::unique_ptr<Shape> *shape);
// Life cycle in pieces: the type (-shape_type, default deftype), then setters, then
// ShapeSetFromOptions (the type's options override the setters), then SetUp.
PetscErrorCode ShapeCreateType(MPI_Comm comm, const char prefix[], const char deftype[], std::unique_ptr<Shape> *shape);
PetscErrorCode ShapeSetFromOptions(Shape &shape);
// Type setter (no-op on other types): the radius of a sphere (m).
void ShapeSphereSetRadius(Shape &shape, double radius);

// Helpers for implementations: finish a template from its node set.
// Groups nodes into clusters of about `per_cluster` nodes by spatial bisection
// and computes their bounding spheres.
PetscErrorCode SurfaceNodesCluster(SurfaceNodes &nodes, PetscInt per_cluster);
// Spreads n nodes evenly over the unit sphere (Fibonacci lattice), unit directions.
void SphereDirections(PetscInt n, std::vector<double> &x, std::vector<double> &y, std::vector<double> &z);
// Area carried by the nodes within eps of a supporting plane, largest over a set
// of directions: the flattest patch of the surface (a face of a cube; about
// 2 pi R eps where the surface is curved with radius R). *dir receives the outward normal.
double SurfaceNodesFlattestPatch(const SurfaceNodes &nodes, double eps, double dir[3] = nullptr, double *spread = nullptr);

// The shapes particles of a simulation are made from; particles store an index.
class ShapeLibrary {
public:
  // Adds a template with its draw weight (> 0; generators pick templates in proportion to it).
  PetscInt Add(std::shared_ptr<const ShapeTemplate> t, double weight = 1.0)
  {
    templates_.push_back(std::move(t));
    cumulative_.push_back((cumulative_.empty() ? 0.0 : cumulative_.back()) + weight);
    return (PetscInt)templates_.size() - 1;
  }
  PetscInt Size() const { return (PetscInt)templates_.size(); }
  const ShapeTemplate &operator[](PetscInt i) const { return *templates_[i]; }
  std::shared_ptr<const ShapeTemplate> Get(PetscInt i) const { return templates_[i]; }
  double Weight(PetscInt i) const { return cumulative_[i] - (i ? cumulative_[i - 1] : 0.0); }
  // The template drawn by a uniform number u in [0, 1), in proportion to the weights.
  PetscInt Draw(double u) const;
  double MaxBoundingRadius() const;
private:
  std::vector<std::shared_ptr<const ShapeTemplate>> templates_;
  std::vector<double> cumulative_; // running sum of the draw weights
};

// Sphere geometry; its SDF is analytic.
struct SphereGeometry { double radius; };
PetscErrorCode ShapeCreate_Sphere(std::unique_ptr<Shape> *);
// Registers the sphere's shape type, kind and library builder (ReefCoreInitialize calls it).
PetscErrorCode ShapeSphereRegisterAll();
// Builds a sphere template directly (tests, generators).
PetscErrorCode SphereTemplateCreate(double radius, PetscInt nodes, std::shared_ptr<ShapeTemplate> *t);

} // namespace reef
