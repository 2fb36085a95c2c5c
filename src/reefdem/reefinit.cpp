// Package initialisation: the core's types plus every module's.
#include <reef/collapse.hpp>
#include <reef/contact.hpp>
#include <reef/shape.hpp>
#if HAVE_REEF_SH
  #include <reef/sh.hpp>
#endif
#if HAVE_REEF_LS
  #include <reef/ls.hpp>
#endif
#if HAVE_REEF_IMAGE
  #include <reef/ctpipeline.hpp>
#endif
#include <reef/shapelib.hpp>
#include <reef/sim.hpp>
#if HAVE_REEF_RFSH
  #include <reef/rfsh.hpp>
#endif

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace reef {

PetscErrorCode ShapeSurfaceMesh(const ShapeTemplate &t, PetscInt cells, std::vector<double> *x, std::vector<std::uint32_t> *tri); // surface.cpp

PetscErrorCode ReefInitializePackage()
{
  static bool done = false;
  PetscFunctionBegin;
  if (done) PetscFunctionReturn(0);
  done = true;
  PetscCall(ReefCoreInitialize());
  PetscCall(ContactLawRegister(CONTACT_FENG, ContactLawCreate_Feng));
  SetShapeSurfaceFunction(ShapeSurfaceMesh); // grain surfaces in snapshots (-output_surfaces)
  // Each module's types, kinds, library types and builders (-shape_library_as) and file options.
#if HAVE_REEF_SH
  PetscCall(ShapeSHRegisterAll());
#endif
#if HAVE_REEF_LS
  PetscCall(ShapeLSRegisterAll());
#endif
#if HAVE_REEF_LS && HAVE_REEF_SH
  PetscCall(LSRegisterLibraryMesh(SHAPE_SH, SHLibraryEntryMesh)); // an SH entry as a level set
#endif
#if HAVE_REEF_IMAGE
  PetscCall(CTPipelineRegisterFileOptions());
#endif
#if HAVE_REEF_RFSH
  PetscCall(RFSHRegisterAll());
#endif
  PetscCall(ColumnCollapseRegisterFileOptions());
  PetscFunctionReturn(0);
}

namespace {

// The -options_file arguments of a list of words (a command line, a file's words).
std::vector<std::string> OptionFilesIn(const std::vector<std::string> &words)
{
  std::vector<std::string> f;
  for (size_t i = 0; i + 1 < words.size(); ++i)
    if (words[i] == "-options_file") f.push_back(words[i + 1]);
  return f;
}

// The words of an options file as PETSc reads it (a '#' starts a comment); false if unreadable.
bool OptionFileWords(const std::string &path, std::vector<std::string> *words)
{
  std::ifstream in(path);
  if (!in) return false;
  std::string line;
  while (std::getline(in, line)) {
    const size_t c = line.find('#');
    if (c != std::string::npos) line.resize(c);
    std::istringstream ls(line);
    std::string        w;
    while (ls >> w) words->push_back(w);
  }
  return true;
}

// Follows the -options_file chain from `path`; on a file that includes itself (directly
// or through others) *why gets the chain. PETSc would recurse until the stack overflows.
void FollowOptionFiles(const std::string &path, std::vector<std::string> &chain, std::vector<std::string> &real, std::string *why)
{
  char             *r    = realpath(path.c_str(), nullptr);
  const std::string id   = r ? r : path;
  std::free(r);
  chain.push_back(path), real.push_back(id);
  for (size_t k = 0; k + 1 < real.size() && why->empty(); ++k)
    if (real[k] == id) {
      for (size_t m = k; m < chain.size(); ++m) *why += (m > k ? " -> " : "") + chain[m];
    }
  std::vector<std::string> words;
  if (why->empty() && chain.size() < 64 && OptionFileWords(path, &words)) // an unreadable file is PETSc's to report
    for (const std::string &f : OptionFilesIn(words)) {
      FollowOptionFiles(f, chain, real, why);
      if (!why->empty()) break;
    }
  chain.pop_back(), real.pop_back();
}

} // namespace

PetscErrorCode ReefInitialize(int *argc, char ***argv, const char file[], const char help[])
{
  std::string why;
  PetscFunctionBegin;
  { // -options_file cycles, before PETSc reads the files
    std::vector<std::string> words, chain, real;
    for (int i = 1; i < *argc; ++i) words.push_back((*argv)[i]);
    if (const char *env = std::getenv("PETSC_OPTIONS")) {
      std::istringstream es(env);
      std::string        w;
      while (es >> w) words.push_back(w);
    }
    std::vector<std::string> roots = OptionFilesIn(words);
    if (file) roots.push_back(file);
    for (const std::string &f : roots)
      if (why.empty()) FollowOptionFiles(f, chain, real, &why);
  }
  if (!why.empty()) { // start PETSc without the options (it would loop) and say why
    int   one   = 1;
    char *argv0[2] = {(*argv)[0], nullptr}, **a0 = argv0;
    PetscCall(PetscInitialize(&one, &a0, NULL, help));
    SETERRQ(PETSC_COMM_WORLD, PETSC_ERR_FILE_UNEXPECTED, "-options_file: the options file %s includes itself (%s); remove the -options_file line that closes the loop", why.substr(0, why.find(" -> ")).c_str(), why.c_str());
  }
  PetscCall(PetscInitialize(argc, argv, file, help));
  PetscCall(InstallCleanUpOnError());
  PetscCall(ReefInitializePackage());
  PetscCall(CheckOutputOptions(PETSC_COMM_WORLD)); // a bad output path fails now, not after the run
  PetscFunctionReturn(0);
}

} // namespace reef
