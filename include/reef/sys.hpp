// Package-level pieces: PETSc includes, version shims, log events, initialisation.
#pragma once

#include <petscsys.h>
#include <petscviewer.h>
#include <petscversion.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>

#if PETSC_VERSION_LT(3, 19, 0) && !defined(PETSC_SUCCESS)
  #define PETSC_SUCCESS 0
#endif

namespace reef {
PetscErrorCode OptionsIntChecked(PetscOptionItems *, const char[], const char[], const char[], PetscInt, PetscInt *, PetscBool *, PetscInt, PetscInt);
PetscErrorCode OptionsRealArrayChecked(PetscOptionItems *, const char[], const char[], const char[], PetscReal[], PetscInt *, PetscBool *);
PetscErrorCode OptionsIntArrayChecked(PetscOptionItems *, const char[], const char[], const char[], PetscInt[], PetscInt *, PetscBool *);
PetscErrorCode OptionsStringArrayChecked(PetscOptionItems *, const char[], const char[], const char[], char *[], PetscInt *, PetscBool *);
}
#undef PetscOptionsInt
#undef PetscOptionsBoundedInt
#undef PetscOptionsRangeInt
#undef PetscOptionsRealArray
#undef PetscOptionsIntArray
#undef PetscOptionsStringArray
#define PetscOptionsInt(a, b, c, d, e, f)            ::reef::OptionsIntChecked(PetscOptionsObject, a, b, c, d, e, f, PETSC_MIN_INT, PETSC_MAX_INT)
#define PetscOptionsBoundedInt(a, b, c, d, e, f, g)  ::reef::OptionsIntChecked(PetscOptionsObject, a, b, c, d, e, f, g, PETSC_MAX_INT)
#define PetscOptionsRangeInt(a, b, c, d, e, f, g, h) ::reef::OptionsIntChecked(PetscOptionsObject, a, b, c, d, e, f, g, h)
#define PetscOptionsRealArray(a, b, c, d, e, f)      ::reef::OptionsRealArrayChecked(PetscOptionsObject, a, b, c, d, e, f)
#define PetscOptionsIntArray(a, b, c, d, e, f)       ::reef::OptionsIntArrayChecked(PetscOptionsObject, a, b, c, d, e, f)
#define PetscOptionsStringArray(a, b, c, d, e, f)    ::reef::OptionsStringArrayChecked(PetscOptionsObject, a, b, c, d, e, f)

namespace reef {

extern PetscClassId REEF_CLASSID;
// One event per phase of the step (names <= 16 characters for -log_view).
extern PetscLogEvent REEF_Migrate, REEF_Ghosts, REEF_BroadPhase, REEF_NarrowPhase,
  REEF_ContactLaw, REEF_Walls, REEF_Integrate, REEF_Output, REEF_Setup;

// Registers the events and the core's types (sphere, linear, hertz, verlet, euler,
// cells, plane, box, lattice, random) and Sim's file options; idempotent. Sim and
// every object lookup call it. Defined by the core's registration (src/register),
// above every object: sys itself registers only the events (ReefEventsRegister).
PetscErrorCode ReefCoreInitialize();
PetscErrorCode ReefEventsRegister();
// ReefCoreInitialize plus every other module's types; idempotent. Called by ReefInitialize.
PetscErrorCode ReefInitializePackage();
// PetscInitialize + ReefInitializePackage. Tutorials call this first, ReefFinalize last.
PetscErrorCode ReefInitialize(int *argc, char ***argv, const char file[], const char help[]);
// Reports options that were set but never used (an error with -options_left_error,
// exit code 2), writes the files held by WriteFileAtFinalize, then PetscFinalize;
// after a run stopped by a signal the exit code is 128 + the signal number.
PetscErrorCode ReefFinalize();

// Writes text to path atomically (temporary file + rename) on rank 0 of comm.
PetscErrorCode WriteFileAtomic(MPI_Comm comm, const std::string &path, const std::string &text);
// Same, but at ReefFinalize, after the unused-option check: with
// -options_left_error and a misspelt option nothing is written.
PetscErrorCode WriteFileAtFinalize(MPI_Comm comm, const std::string &path, const std::string &text);

// Checks, before any work, that the output file `path` given by option `option`
// can be written: its folder exists and is writable and the path is not a folder.
PetscErrorCode CheckOutputPath(MPI_Comm comm, const char option[], const std::string &path);
// A file option of a program: each part registers its own (Sim and the output its
// -summary, -checkpoint, ...; a scene, a kind, a tool theirs) before ReefInitialize
// checks them. Out: a file written; In: a file read (FILE.h5:/group names FILE.h5);
// InOut: either; Prefix: files written under a prefix, one per `beside` suffix.
enum class FileRole { Out, In, InOut, Prefix };
struct FileOption {
  std::string              option;       // with its dash: "-summary"
  FileRole                 role = FileRole::Out;
  std::vector<std::string> beside;       // further files: path + suffix (Prefix: prefix + suffix)
  std::string              ext_from, ext_to; // a sidecar: the path with ext_from replaced by ext_to (.h5 -> .xmf)
  std::string              may_replace;  // an input option this output may be the same file as (replaced whole)
};
// Registers (or replaces) a file option; drivers register theirs before ReefInitialize.
PetscErrorCode FileOptionRegister(const FileOption &o);
PetscErrorCode FileOptionRegister(const std::string &option, FileRole role, const std::vector<std::string> &beside = {}, const std::string &ext_from = "", const std::string &ext_to = "",
                                  const std::string &may_replace = "");
// Checks every file named in the options database by a registered file option:
// output folders exist and are writable, inputs exist, and no output is the same
// file as another output or an input (unless may_replace allows it). ReefInitialize
// calls it, so a bad set of paths fails at start.
PetscErrorCode CheckOutputOptions(MPI_Comm comm);

// The first message, in rank order, of those the ranks hold ("" on a rank with none):
// every rank gets it (collective). For checks whose failure one rank alone sees.
PetscErrorCode FirstMessage(MPI_Comm comm, const std::string &mine, std::string *first);

// Runs fn without PETSc's report of an error it raises: *message gets the error's first
// message, and its code is returned, so that the caller can say it with its context
// (the file, the group, the dataset) in one error of its own.
PetscErrorCode CallQuietly(const std::function<PetscErrorCode()> &fn, std::string *message);

// Integer options are parsed through a range check: PETSc's own conversion
// wraps values beyond PetscInt (4294967297 -> 1). Used by PetscOptionsInt and
// PetscOptionsBoundedInt/RangeInt below, so every ReefDEM object gets it.
PetscErrorCode OptionsIntChecked(PetscOptionItems *items, const char opt[], const char text[], const char man[], PetscInt current, PetscInt *value, PetscBool *set,
                                 PetscInt lb, PetscInt ub);

// Array options (PetscOptionsRealArray/IntArray/StringArray above): *n on entry is the
// most values the option takes; more is an error (PETSc drops the rest without a word),
// and so is an integer beyond PetscInt.

// With -options_left_error: an error now, naming them, if options were set that nothing
// has read (misspelt, or not read by the types chosen). Sim::Run calls it before its
// first step, so a misspelt option stops the run before the work, not after it.
PetscErrorCode CheckUnusedOptions(MPI_Comm comm);

// Temporary files in progress (a .tmp before its rename): removed at exit, also on an
// error, an uncaught exception or an allocation failure, wherever code still runs; so
// are the lock files Open MPI's shared file pointers keep beside them (FILE-N-M.lock).
void TempFileAdd(const std::string &path);
void TempFileDone(const std::string &path);
void RemoveLockFiles(const std::string &path);
// Installs the error handler that removes them at the first error (ReefInitialize calls it).
PetscErrorCode InstallCleanUpOnError();

// A write that failed during a run (a snapshot, a checkpoint on a full disk): Sim::Run
// stops after it as after a signal, the summary says so ("complete": false,
// "output_error"), and ReefFinalize exits with PETSC_ERR_FILE_WRITE.
void               SetOutputFailure(const std::string &message);
const std::string &OutputFailure();

// Runs stopped by SIGTERM or SIGINT (Sim::Run finishes the step, writes the
// checkpoint and returns): 0 while none came, else the signal number.
int  InterruptSignal();
void SetInterruptSignal(int sig);


// Base of every ReefDEM object: communicator, registered type name, options prefix.
class Object {
public:
  virtual ~Object() = default;
  virtual PetscErrorCode SetFromOptions(PetscOptionItems *PetscOptionsObject) { return 0; }
  virtual PetscErrorCode View(PetscViewer) const = 0;
  const std::string &Type() const { return type_; }
  const std::string &Prefix() const { return prefix_; }
  MPI_Comm           Comm() const { return comm_; }
  void               SetIdentity(MPI_Comm comm, const std::string &type, const std::string &prefix) { comm_ = comm; type_ = type; prefix_ = prefix; }

protected:
  MPI_Comm    comm_ = MPI_COMM_NULL;
  std::string type_, prefix_;
};

// A name-keyed list of factories for one interface. The PetscFunctionList
// gives -help listings; the names give the "valid types" of error messages.
struct Registry {
  PetscFunctionList   list = nullptr;
  std::vector<std::string> names;
  PetscErrorCode Add(const char name[], void (*fn)(void));
  std::string    Names() const; // "a, b, c"
};

// The object life cycle, as PETSc has it, in pieces:
//   ObjectCreateType     creates an object of the type named by option `option`
//                        (default `deftype`, the type a driver chooses in code);
//   setters              the driver's values for this scene (type-specific setters);
//   ObjectSetFromOptions reads the type's options under the object's prefix, which
//                        override the setters' values;
//   SetUp                (objects that have one) checks and builds.
// ObjectCreate does the first and third at once.
template <class T>
PetscErrorCode ObjectCreateType(MPI_Comm comm, const char prefix[], const char option[], const char deftype[], const char heading[], const Registry &reg,
                                std::unique_ptr<T> *obj)
{
  using Factory = PetscErrorCode (*)(std::unique_ptr<T> *);
  char      type[64];
  PetscBool set;
  Factory   create = nullptr;

  PetscFunctionBegin;
  PetscCall(ReefCoreInitialize()); // the core's types are registered before any lookup
  PetscCall(PetscStrncpy(type, deftype, sizeof(type)));
  PetscOptionsBegin(comm, prefix, heading, "ReefDEM");
  PetscCall(PetscOptionsFList(option, heading, "ObjectCreate", reg.list, type, type, sizeof(type), &set));
  PetscOptionsEnd();
  PetscCall(PetscFunctionListFind(reg.list, type, &create));
  PetscCheck(create, comm, PETSC_ERR_ARG_UNKNOWN_TYPE, "Unknown type \"%s\" for option -%s%s; valid types are: %s", type, prefix ? prefix : "", option + 1,
             reg.Names().c_str());
  PetscCall(create(obj));
  (*obj)->SetIdentity(comm, type, prefix ? prefix : "");
  PetscFunctionReturn(0);
}

// Reads the options of an object made by ObjectCreateType, under its prefix. The
// -help heading names the type: PETSc prints a (prefix, heading) pair only once.
template <class T>
PetscErrorCode ObjectSetFromOptions(T &obj, const char heading[])
{
  const std::string title = std::string(heading) + ": " + obj.Type();
  PetscFunctionBegin;
  PetscOptionsBegin(obj.Comm(), obj.Prefix().empty() ? NULL : obj.Prefix().c_str(), title.c_str(), "ReefDEM");
  PetscCall(obj.SetFromOptions(PetscOptionsObject));
  PetscOptionsEnd();
  PetscFunctionReturn(0);
}

// Creates an object of the type named by option `option` (default `deftype`),
// then reads the type's options: ObjectCreateType + ObjectSetFromOptions.
template <class T>
PetscErrorCode ObjectCreate(MPI_Comm comm, const char prefix[], const char option[], const char deftype[], const char heading[], const Registry &reg,
                            std::unique_ptr<T> *obj)
{
  PetscFunctionBegin;
  PetscCall(ObjectCreateType(comm, prefix, option, deftype, heading, reg, obj));
  PetscCall(ObjectSetFromOptions(**obj, heading));
  PetscFunctionReturn(0);
}

} // namespace reef
