// Shape library files: one HDF5 file, one group per template (docs/shape-library.md).
//
// A group holds the template's native type, one or more representations (SH
// coefficients with their affine map, a level-set grid, a sphere radius), its
// mass properties and morphology descriptors, a draw weight and where it came
// from. reef-ct -ct_library, reef-shfit -o and reef-rfsh -o write it through
// ShapeLibraryWriter; -shape_library FILE.h5 loads every group of a file into a
// run through ShapeLibraryLoad, building each template once (particles share it).
#pragma once

#include <reef/shape.hpp>

#include <map>
#include <string>
#include <utility>
#include <vector>

namespace reef {

inline constexpr const char *SHAPE_LIBRARY_FORMAT = "reefdem-shape-library";
inline constexpr int         SHAPE_LIBRARY_VERSION = 1;

// A level-set grid: phi (> 0 inside, m) on dims nodes, x fastest, first node at origin (m).
struct ShapeLibraryGrid {
  long long          dims[3] = {0, 0, 0};
  double             spacing = 0, origin[3] = {0, 0, 0};
  std::vector<float> phi;
};

// Everything one group holds. Absent parts are empty (sh_degree < 0, ls empty, radius 0).
struct ShapeLibraryEntry {
  std::string name;              // group name
  std::string type;              // native representation: "sh" | "ls" | "sphere"
  double      weight = 1;        // draw weight (> 0)
  // Provenance: "ct" (source scan file, label), "shfit" (source surface), "rfsh" (source library, seed, index).
  std::string provenance;
  std::string source;
  long long   label = -1, seed = -1;
  // SH representation: r(u) = sum a_k Y_k(u) in fit space y = A (x - o).
  int                 sh_degree = -1;
  std::vector<double> sh_coeffs;
  double              sh_affine[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  double              sh_offset[3] = {0, 0, 0};
  // LS representation: the main grid, and further grids (e.g. other spacings) kept as subgroups.
  ShapeLibraryGrid ls;
  std::vector<std::pair<std::string, ShapeLibraryGrid>> ls_more;
  // Sphere representation.
  double radius = 0;
  // Mass properties of the stored shape (0: not stored).
  double volume = 0, apparent_volume = 0, equivalent_diameter = 0, surface_area = 0, bounding_radius = 0;
  double inertia[3] = {0, 0, 0}; // principal moments per unit density (m^5)
  // Morphology descriptors (reef-ct's definitions): a_yx, a_zx, sphericity, roundness, porosity, ...
  std::map<std::string, double> morph;
  // Parameters of a registered type of its own (ShapeLibraryRegisterType), by attribute name.
  std::map<std::string, std::vector<double>> params;

  bool HasSH() const { return sh_degree >= 0; }
  bool HasLS() const { return !ls.phi.empty(); }
};

// Writes a library atomically: groups go to PATH.tmp, Close() renames it to PATH.
// A writer that is destroyed without Close() removes the temporary file.
class ShapeLibraryWriter {
public:
  ~ShapeLibraryWriter();
  // attrs: file attributes (e.g. scheme, voxel_size as text, source). append: start from PATH's groups.
  PetscErrorCode Open(const std::string &path, const std::map<std::string, std::string> &attrs, bool append = false);
  PetscErrorCode Add(const ShapeLibraryEntry &e); // replaces a group of the same name
  PetscErrorCode Close();
  bool           IsOpen() const { return file_ >= 0; }

private:
  std::string path_;
  long long   file_ = -1;
};

// One group of a library file as a type's reader and writer see it (attributes only).
class ShapeLibraryGroup {
public:
  ShapeLibraryGroup(long long id, std::string where) : id_(id), where_(std::move(where)) {}
  const std::string &Where() const { return where_; } // "Shape library F, group G", for messages
  bool   PutReal(const char name[], const double *v, size_t n = 1);
  bool   PutString(const char name[], const std::string &v);
  size_t Count(const char name[]) const;                          // values of attribute name (0: absent)
  bool   GetReal(const char name[], double *v, size_t n = 1) const; // exactly n values
  bool   GetString(const char name[], std::string *v) const;
private:
  long long   id_;
  std::string where_;
};
// A type of group (the "type" attribute, a template's native representation). The
// built-in types' data (sh_coeffs, the phi grid, radius) are fields of the entry that
// the reader and writer here handle; a type of its own stores its parameters
// (ShapeLibraryEntry::params) through write and read. Each kind registers its type.
struct ShapeLibraryType {
  std::string              name;  // "sphere", "sh", "ls", ...
  std::vector<std::string> attrs; // its own scalar attributes (not morphology descriptors)
  PetscErrorCode (*write)(ShapeLibraryGroup &g, const ShapeLibraryEntry &e) = nullptr; // every entry: writes what it holds of this type
  PetscErrorCode (*read)(const ShapeLibraryGroup &g, ShapeLibraryEntry *e)  = nullptr; // every group: reads what it holds of this type
  // A group of this native type holds what the type needs (where: the group, for messages).
  PetscErrorCode (*check)(const ShapeLibraryEntry &e, const std::string &where) = nullptr;
};
PetscErrorCode ShapeLibraryRegisterType(const ShapeLibraryType &t);

// Writes entries to PATH in one go (Open, Add each, Close).
PetscErrorCode ShapeLibraryWrite(const std::string &path, const std::vector<ShapeLibraryEntry> &entries, const std::map<std::string, std::string> &attrs);
// Reads every group of a library (data: also the LS grids). Each bad group is an error naming it and the cause.
PetscErrorCode ShapeLibraryRead(const std::string &path, bool data, std::vector<ShapeLibraryEntry> *entries, std::map<std::string, std::string> *attrs = nullptr);
// Reads the level-set grid of any group: an entry ("/p0003") or a further grid of one ("/p0003/ls_200um").
PetscErrorCode ShapeLibraryReadGrid(const std::string &path, const std::string &group, ShapeLibraryGrid *grid);
// Reads one group.
PetscErrorCode ShapeLibraryReadEntry(const std::string &path, const std::string &group, bool data, ShapeLibraryEntry *e);

// Builds the template of an entry in a given representation ("sh", "ls", "sphere");
// options of that shape type are read under prefix (-shape_ls_spacing, -shape_sh_nodes, ...).
using ShapeLibraryBuildFn = PetscErrorCode (*)(MPI_Comm comm, const char prefix[], const ShapeLibraryEntry &e, std::shared_ptr<ShapeTemplate> *t);
PetscErrorCode ShapeLibraryRegisterBuilder(const char as[], ShapeLibraryBuildFn fn);
// A check, before any build, that an entry can be built in representation `as` (a message naming the group).
using ShapeLibraryCheckFn = PetscErrorCode (*)(MPI_Comm comm, const std::string &path, const ShapeLibraryEntry &e);
PetscErrorCode ShapeLibraryRegisterBuilderCheck(const char as[], ShapeLibraryCheckFn fn);
// A representation may also register a builder of all its entries at once (the LS templates'
// cache, include/reef/templatecache.hpp): ShapeLibraryLoad hands it every entry of the library
// built in that representation, in file order, and it returns one template per entry.
using ShapeLibraryBuildManyFn = PetscErrorCode (*)(MPI_Comm comm, const char prefix[], const std::string &path, const std::vector<const ShapeLibraryEntry *> &entries,
                                                   std::vector<std::shared_ptr<ShapeTemplate>> *t);
PetscErrorCode ShapeLibraryRegisterBuilderMany(const char as[], ShapeLibraryBuildManyFn fn);
// One entry through fn; a failure is said with the library's file, the group and rep.
PetscErrorCode ShapeLibraryBuildOne(MPI_Comm comm, const char prefix[], const std::string &path, const ShapeLibraryEntry &e, const std::string &rep, ShapeLibraryBuildFn fn,
                                    std::shared_ptr<ShapeTemplate> *t);

struct ShapeLibraryLoadInfo {
  PetscInt    templates = 0;
  size_t      geometry_bytes = 0, node_count = 0;
  std::string as;
};
// Fails with a message naming `what` when bytes exceed the memory this machine has.
PetscErrorCode ShapeCheckAllocation(double bytes, const std::string &what);

// Loads every group of PATH into lib as representation `as` (sh | ls | native), each template built once
// with its group's draw weight. Collective: every rank builds the same templates.
PetscErrorCode ShapeLibraryLoad(MPI_Comm comm, const char prefix[], const std::string &path, const std::string &as, ShapeLibrary *lib, ShapeLibraryLoadInfo *info);

PetscErrorCode ShapeLibraryBuild_Sphere(MPI_Comm comm, const char prefix[], const ShapeLibraryEntry &e, std::shared_ptr<ShapeTemplate> *t);
// The registered types' names, ", "-separated (messages).
std::string ShapeLibraryTypeNames();

} // namespace reef
