// Wall "box": the six inner faces of an axis-aligned box. Faces can be left
// open, removed at a time (the column collapse opens one), or moved.
#include <reef/wall.hpp>

#include <cstring>

namespace reef {
namespace {

const char *FaceNames[6] = {"xmin", "xmax", "ymin", "ymax", "zmin", "zmax"};

PetscInt FaceIndex(const char *s)
{
  for (PetscInt f = 0; f < 6; ++f)
    if (!std::strcmp(s, FaceNames[f])) return f;
  return -1;
}

class WallBox : public Wall {
public:
  PetscErrorCode SetFromOptions(PetscOptionItems *PetscOptionsObject) override
  {
    PetscReal *lo = lo_, *hi = hi_; // defaults: WallBoxSetBounds, else the unit cube
    PetscInt  nlo = 3, nhi = 3, nopen = 6;
    PetscBool set;
    char     *open[6];
    char      rface[16] = "", mface[16] = "";
    double    trem = -1, tmove = 0, vmove = 0;
    PetscFunctionBegin;
    PetscOptionsHeadBegin(PetscOptionsObject, "Box wall options");
    PetscCall(PetscOptionsRealArray("-wall_box_lo", "Lower corner x,y,z (m)", "WallBox", lo, &nlo, &set));
    PetscCheck(!set || nlo == 3, comm_, PETSC_ERR_ARG_SIZ, "-%swall_box_lo needs 3 values, got %" PetscInt_FMT, prefix_.c_str(), nlo);
    PetscCall(PetscOptionsRealArray("-wall_box_hi", "Upper corner x,y,z (m)", "WallBox", hi, &nhi, &set));
    PetscCheck(!set || nhi == 3, comm_, PETSC_ERR_ARG_SIZ, "-%swall_box_hi needs 3 values, got %" PetscInt_FMT, prefix_.c_str(), nhi);
    PetscCall(PetscOptionsStringArray("-wall_box_open", "Faces left open: xmin,xmax,ymin,ymax,zmin,zmax", "WallBox", open, &nopen, &set));
    if (!set) nopen = 0;
    PetscCall(PetscOptionsString("-wall_box_remove_face", "Face removed at -wall_box_remove_time", "WallBox", rface, rface, sizeof(rface), NULL));
    PetscCall(PetscOptionsReal("-wall_box_remove_time", "Time at which that face is removed (s)", "WallBox", trem, &trem, NULL));
    PetscCall(PetscOptionsString("-wall_box_move_face", "Face moved along its inward normal", "WallBox", mface, mface, sizeof(mface), NULL));
    PetscCall(PetscOptionsReal("-wall_box_move_velocity", "Speed of that face along its inward normal (m/s)", "WallBox", vmove, &vmove, NULL));
    PetscCall(PetscOptionsReal("-wall_box_move_time", "Time at which it starts moving (s)", "WallBox", tmove, &tmove, NULL));
    PetscCall(PetscOptionsReal("-wall_E", "Young's modulus of the walls (Pa; 0: the particle's)", "Wall", E_, &E_, NULL));
    PetscCall(PetscOptionsReal("-wall_nu", "Poisson's ratio of the walls", "Wall", nu_, &nu_, NULL));
    PetscOptionsHeadEnd();
    for (int a = 0; a < 3; ++a)
      PetscCheck(hi[a] > lo[a], comm_, PETSC_ERR_ARG_OUTOFRANGE, "-%swall_box_hi must exceed -%swall_box_lo in every direction (axis %d: %g <= %g)", prefix_.c_str(), prefix_.c_str(), a,
                 hi[a], lo[a]);
    bool keep[6];
    for (int f = 0; f < 6; ++f) keep[f] = set ? true : !open_[f]; // -wall_box_open replaces WallBoxSetOpen
    for (PetscInt i = 0; i < nopen; ++i) {
      const PetscInt f = FaceIndex(open[i]);
      PetscCheck(f >= 0, comm_, PETSC_ERR_ARG_WRONG, "-%swall_box_open: unknown face \"%s\"; valid faces are xmin, xmax, ymin, ymax, zmin, zmax", prefix_.c_str(), open[i]);
      keep[f] = false;
      PetscCall(PetscFree(open[i]));
    }
    PetscInt fr = -1, fm = -1;
    if (rface[0]) {
      fr = FaceIndex(rface);
      PetscCheck(fr >= 0, comm_, PETSC_ERR_ARG_WRONG, "-%swall_box_remove_face: unknown face \"%s\"; valid faces are xmin, xmax, ymin, ymax, zmin, zmax", prefix_.c_str(), rface);
      PetscCheck(trem >= 0, comm_, PETSC_ERR_ARG_WRONG, "-%swall_box_remove_face needs -%swall_box_remove_time >= 0", prefix_.c_str(), prefix_.c_str());
    }
    if (mface[0]) {
      fm = FaceIndex(mface);
      PetscCheck(fm >= 0, comm_, PETSC_ERR_ARG_WRONG, "-%swall_box_move_face: unknown face \"%s\"; valid faces are xmin, xmax, ymin, ymax, zmin, zmax", prefix_.c_str(), mface);
    }
    planes_.clear();
    for (PetscInt f = 0; f < 6; ++f) {
      if (!keep[f]) continue;
      WallPlane w;
      const int a = (int)(f / 2);
      const double s = (f % 2 == 0) ? 1.0 : -1.0; // inward
      w.name = FaceNames[f];
      for (int k = 0; k < 3; ++k) w.p0[k] = 0.5 * (lo[k] + hi[k]), w.n[k] = 0;
      w.p0[a] = (f % 2 == 0) ? lo[a] : hi[a];
      w.n[a]  = s;
      if (f == fr) w.t_remove = trem;
      if (f == fm) { w.v[a] = s * vmove; w.t_move = tmove; }
      planes_.push_back(w);
    }
    PetscFunctionReturn(0);
  }
  PetscErrorCode View(PetscViewer v) const override
  {
    PetscFunctionBegin;
    PetscCall(PetscViewerASCIIPrintf(v, "Wall box [%g, %g] x [%g, %g] x [%g, %g] with %zu faces:", lo_[0], hi_[0], lo_[1], hi_[1], lo_[2], hi_[2], planes_.size()));
    for (auto &w : planes_) PetscCall(PetscViewerASCIIPrintf(v, " %s%s", w.name.c_str(), w.t_remove >= 0 ? "(removed later)" : ""));
    PetscCall(PetscViewerASCIIPrintf(v, "\n"));
    PetscFunctionReturn(0);
  }

  void SetBounds(const double lo[3], const double hi[3])
  {
    for (int a = 0; a < 3; ++a) lo_[a] = lo[a], hi_[a] = hi[a];
  }
  PetscErrorCode SetOpen(const std::vector<std::string> &faces)
  {
    PetscFunctionBegin;
    for (bool &o : open_) o = false;
    for (const std::string &name : faces) {
      const PetscInt f = FaceIndex(name.c_str());
      PetscCheck(f >= 0, comm_, PETSC_ERR_ARG_WRONG, "WallBoxSetOpen: unknown face \"%s\"; valid faces are xmin, xmax, ymin, ymax, zmin, zmax", name.c_str());
      open_[f] = true;
    }
    PetscFunctionReturn(0);
  }

private:
  double lo_[3] = {0, 0, 0}, hi_[3] = {1, 1, 1};
  bool   open_[6] = {false, false, false, false, false, false}; // WallBoxSetOpen; -wall_box_open overrides
};

} // namespace

void WallBoxSetBounds(Wall &w, const double lo[3], const double hi[3])
{
  if (auto *b = dynamic_cast<WallBox *>(&w)) b->SetBounds(lo, hi);
}

PetscErrorCode WallBoxSetOpen(Wall &w, const std::vector<std::string> &faces)
{
  PetscFunctionBegin;
  if (auto *b = dynamic_cast<WallBox *>(&w)) PetscCall(b->SetOpen(faces));
  PetscFunctionReturn(0);
}

PetscErrorCode WallCreate_Box(std::unique_ptr<Wall> *w)
{
  PetscFunctionBegin;
  PetscCallCXX(*w = std::make_unique<WallBox>());
  PetscFunctionReturn(0);
}

} // namespace reef
