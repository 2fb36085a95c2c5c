// Walls: analytic boundaries. Every wall type resolves to half-space planes
// that may move at a constant velocity and be removed at a given time.
#pragma once

#include <reef/sys.hpp>

#include <string>
#include <vector>

namespace reef {

inline constexpr const char *WALL_PLANE = "plane";
inline constexpr const char *WALL_BOX   = "box";

// Particles live on the side the normal points to; Phi = -(n . (x - p)) > 0 behind it.
struct WallPlane {
  std::string name;             // e.g. "xmax"
  double p0[3] = {0, 0, 0};     // a point of the plane at t = 0
  double n[3]  = {0, 0, 1};     // unit normal, pointing into the domain
  double v[3]  = {0, 0, 0};     // velocity of the plane
  double t_remove = -1;         // removed from this time on (< 0: never)
  double t_move   = 0;          // starts moving at this time
  bool   Active(double t) const { return t_remove < 0 || t < t_remove; }
  void   Point(double t, double p[3]) const
  {
    const double s = t > t_move ? t - t_move : 0;
    for (int k = 0; k < 3; ++k) p[k] = p0[k] + v[k] * s;
  }
  void Velocity(double t, double u[3]) const
  {
    for (int k = 0; k < 3; ++k) u[k] = t > t_move ? v[k] : 0;
  }
};

class Wall : public Object {
public:
  virtual PetscErrorCode SetUp() { return 0; }
  const std::vector<WallPlane> &Planes() const { return planes_; }
  double E() const { return E_; }
  double Nu() const { return nu_; }

protected:
  std::vector<WallPlane> planes_;
  double E_ = 0, nu_ = 0; // material (0: take the particle's)
};

using WallCreateFn = PetscErrorCode (*)(std::unique_ptr<Wall> *);
PetscErrorCode WallRegister(const char name[], WallCreateFn create);
// Reads -wall_type under prefix; returns null in *wall when -wall_type is not given.
PetscErrorCode WallCreate(MPI_Comm comm, const char prefix[], std::unique_ptr<Wall> *wall);
// Life cycle in pieces: the type (-wall_type under prefix, default deftype, made
// whether or not the option is given), then setters, then WallSetFromOptions,
// which reads the type's options (they override the setters) and sets it up.
PetscErrorCode WallCreateType(MPI_Comm comm, const char prefix[], const char deftype[], std::unique_ptr<Wall> *wall);
PetscErrorCode WallSetFromOptions(Wall &wall);
// Type setters: no-ops on walls of another type.
void WallBoxSetBounds(Wall &w, const double lo[3], const double hi[3]);
void WallPlaneSetPlane(Wall &w, const double point[3], const double normal[3]);
// Faces of a box left open (xmin, xmax, ymin, ymax, zmin, zmax); -wall_box_open replaces them.
PetscErrorCode WallBoxSetOpen(Wall &w, const std::vector<std::string> &faces);
// A wall made in code from the given planes (drivers: e.g. a box with a gate, several walls).
PetscErrorCode WallCreateFromPlanes(MPI_Comm comm, const std::string &name, const std::vector<WallPlane> &planes, std::unique_ptr<Wall> *wall);
PetscErrorCode WallCreate_Plane(std::unique_ptr<Wall> *);
PetscErrorCode WallCreate_Box(std::unique_ptr<Wall> *);

} // namespace reef
