// A cache of built level-set templates (docs/shape-library.md, "Template cache").
//
// Loading a shape library as LS templates (-shape_library_as ls, or native LS groups)
// builds every grid, its surface nodes and mass properties, which takes minutes for
// thousands of grains. The first run stores what the build made in one HDF5 file beside
// the library, LIB.templates-<key>.h5; every later run and restart with the same library
// content and the same build options reads it instead. The key hashes the data of every
// entry the build reads and every option that changes the build, with LS_BUILD_VERSION;
// a cache file that is corrupt, truncated or of another key is rebuilt with a warning.
// -shape_cache PATH|DIR/|none puts it elsewhere or turns it off; -shape_cache_view says
// what happened.
#pragma once

#include <reef/ls.hpp>
#include <reef/shapelib.hpp>

#include <string>
#include <vector>

namespace reef {

inline constexpr const char *TEMPLATE_CACHE_FORMAT  = "reefdem-template-cache";
inline constexpr int         TEMPLATE_CACHE_VERSION = 1;

// The build options of LS templates made from library entries, and the entries' data, as the
// cache key: 32 hex digits. spec: LSBuildSpecFromOptions' result (precision and band are not
// part of it: they are applied to the cached parts on loading).
std::string TemplateCacheKeyLS(const LSBuildSpec &spec, const std::vector<const ShapeLibraryEntry *> &entries);
// The cache file of library `library` for key: "" (off) when opt is "none"; opt "" gives the
// default place beside the library; a folder (existing, or ending in '/') gets the default name
// inside it; anything else is the file itself.
std::string TemplateCachePath(const std::string &library, const std::string &opt, const std::string &key);
// Writes parts (one per entry, in order) to path atomically, under key.
PetscErrorCode TemplateCacheWrite(const std::string &path, const std::string &key, const std::vector<LSTemplateParts> &parts);
// Reads path into parts; an error (naming path and the cause) unless it is a whole cache
// file of this format, version and key holding exactly n templates whose checksums hold.
PetscErrorCode TemplateCacheRead(const std::string &path, const std::string &key, size_t n, std::vector<LSTemplateParts> *parts);

// (The LS entries' spec: ShapeLibraryLSSpec, reef/ls.hpp.)
// ShapeLibraryBuildManyFn of representation "ls": the cache, else the builds (registered by ReefInitializePackage).
PetscErrorCode ShapeLibraryBuildMany_LS(MPI_Comm comm, const char prefix[], const std::string &path, const std::vector<const ShapeLibraryEntry *> &entries,
                                        std::vector<std::shared_ptr<ShapeTemplate>> *t);

} // namespace reef
