// Package events, registries, option helpers and atomic file output.
#include <reef/atomicfile.hpp>
#include <reef/sys.hpp>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <exception>
#include <new>
#include <sys/resource.h>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <glob.h>
#include <sys/stat.h>
#include <unistd.h>

// Open MPI's shared-memory shared-file-pointer component (OMPIO sharedfp/sm) keeps
// a named POSIX semaphore per file name in /dev/shm while a file is open. A run
// killed while it holds one (kill -9 in the middle of an HDF5 write) leaves it
// locked, and every later open of a file of that name -- by any run on the
// machine -- then waits for ever. ReefDEM never uses shared file pointers, so
// before MPI starts (this runs when the program loads) it asks Open MPI to leave
// that component out; the others lock with fcntl, which dies with the process.
// A user's own OMPI_MCA_sharedfp is kept.
__attribute__((constructor)) static void ReefAvoidSharedFilePointerSemaphores() { setenv("OMPI_MCA_sharedfp", "^sm", 0); }

namespace reef {

PetscClassId  REEF_CLASSID = 0;
PetscLogEvent REEF_Migrate, REEF_Ghosts, REEF_BroadPhase, REEF_NarrowPhase, REEF_ContactLaw, REEF_Walls, REEF_Integrate, REEF_Output, REEF_Setup;

PetscErrorCode ReefEventsRegister()
{
  PetscFunctionBegin;
  PetscCall(PetscClassIdRegister("Reef", &REEF_CLASSID));
  PetscCall(PetscLogEventRegister("ReefSetUp", REEF_CLASSID, &REEF_Setup));
  PetscCall(PetscLogEventRegister("ReefMigrate", REEF_CLASSID, &REEF_Migrate));
  PetscCall(PetscLogEventRegister("ReefGhosts", REEF_CLASSID, &REEF_Ghosts));
  PetscCall(PetscLogEventRegister("ReefBroadPhase", REEF_CLASSID, &REEF_BroadPhase));
  PetscCall(PetscLogEventRegister("ReefNarrowPhase", REEF_CLASSID, &REEF_NarrowPhase));
  PetscCall(PetscLogEventRegister("ReefContactLaw", REEF_CLASSID, &REEF_ContactLaw));
  PetscCall(PetscLogEventRegister("ReefWalls", REEF_CLASSID, &REEF_Walls));
  PetscCall(PetscLogEventRegister("ReefIntegrate", REEF_CLASSID, &REEF_Integrate));
  PetscCall(PetscLogEventRegister("ReefOutput", REEF_CLASSID, &REEF_Output));
  PetscFunctionReturn(0);
}

PetscErrorCode Registry::Add(const char name[], void (*fn)(void))
{
  PetscFunctionBegin;
  PetscCall(PetscFunctionListAdd_Private(&list, name, fn));
  for (auto &n : names)
    if (n == name) PetscFunctionReturn(0);
  PetscCallCXX(names.emplace_back(name));
  PetscFunctionReturn(0);
}

std::string Registry::Names() const
{
  std::string s;
  for (size_t i = 0; i < names.size(); ++i) s += (i ? ", " : "") + names[i];
  return s;
}

namespace {
struct DeferredFile {
  MPI_Comm    comm;
  std::string path, text;
};
std::vector<DeferredFile> deferred;
} // namespace

PetscErrorCode WriteFileAtFinalize(MPI_Comm comm, const std::string &path, const std::string &text)
{
  PetscFunctionBegin;
  for (auto &d : deferred)
    if (d.path == path) {
      d.text = text;
      PetscFunctionReturn(0);
    }
  PetscCallCXX(deferred.push_back({comm, path, text}));
  PetscFunctionReturn(0);
}

PetscErrorCode ReefFinalize()
{
  PetscInt  nleft = 0;
  PetscBool left_error = PETSC_FALSE;
  PetscFunctionBegin;
  PetscCall(PetscOptionsGetBool(NULL, NULL, "-options_left_error", &left_error, NULL));
  PetscCall(PetscOptionsAllUsed(NULL, &nleft));
  if (nleft) {
    char    **names, **values;
    PetscInt  n;
    PetscCall(PetscOptionsLeftGet(NULL, &n, &names, &values));
    for (PetscInt i = 0; i < n; ++i) PetscCall(PetscPrintf(PETSC_COMM_WORLD, "WARNING: option -%s was set but never used (misspelt, or not read by the types chosen)\n", names[i]));
    PetscCall(PetscOptionsLeftRestore(NULL, &n, &names, &values));
    if (left_error) {
      for (auto &d : deferred) PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%s not written: -options_left_error and an unused option\n", d.path.c_str()));
      deferred.clear();
      PetscCall(PetscFinalize());
      std::exit(2);
    }
  }
  for (auto &d : deferred) PetscCall(WriteFileAtomic(d.comm, d.path, d.text));
  deferred.clear();
  if (!OutputFailure().empty()) {
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "Run stopped early: an output could not be written (%s); the summary is marked incomplete\n", OutputFailure().c_str()));
    PetscCall(PetscFinalize());
    std::exit(PETSC_ERR_FILE_WRITE);
  }
  if (const int sig = InterruptSignal()) {
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "Run stopped early by signal %d (%s): results are incomplete\n", sig, sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "signal"));
    PetscCall(PetscFinalize());
    std::exit(128 + sig);
  }
  return PetscFinalize();
}

std::string AtomicFileBegin(MPI_Comm comm, const std::string &path, const char suffix[])
{
  PetscMPIInt rank = 0;
  MPI_Comm_rank(comm, &rank);
  const std::string tmp = path + suffix;
  if (rank == 0) TempFileAdd(tmp);
  return tmp;
}

PetscErrorCode AtomicFileEnd(MPI_Comm comm, const std::string &path, const char suffix[], bool ok)
{
  PetscMPIInt rank;
  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  const std::string tmp = path + suffix;
  if (rank == 0 && !ok) { // leave no half file behind; the target keeps what it had
    std::remove(tmp.c_str());
    RemoveLockFiles(tmp);
  }
  if (rank == 0 && ok) PetscCheck(std::rename(tmp.c_str(), path.c_str()) == 0, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "Cannot rename %s to %s", tmp.c_str(), path.c_str());
  if (rank == 0) TempFileDone(tmp);
  if (comm != PETSC_COMM_SELF) PetscCallMPI(MPI_Barrier(comm)); // the file is there for every rank
  PetscFunctionReturn(0);
}

PetscErrorCode WriteAtomic(MPI_Comm comm, const std::string &path, const char suffix[], const std::function<PetscErrorCode(const std::string &tmp)> &write)
{
  PetscFunctionBegin;
  const PetscErrorCode ierr = write(AtomicFileBegin(comm, path, suffix));
  int                  bad  = ierr != 0, any = bad;
  if (comm != PETSC_COMM_SELF) PetscCallMPI(MPI_Allreduce(&bad, &any, 1, MPI_INT, MPI_MAX, comm)); // every rank has written and closed it
  PetscCall(AtomicFileEnd(comm, path, suffix, !any));
  PetscCall(ierr);
  PetscCheck(!any, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "Writing %s%s failed on another rank", path.c_str(), suffix);
  PetscFunctionReturn(0);
}

PetscErrorCode WriteStreamAtomic(MPI_Comm comm, const std::string &path, const std::function<bool(FILE *)> &write)
{
  PetscMPIInt rank;
  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  if (rank != 0) PetscFunctionReturn(0);
  PetscCall(WriteAtomic(PETSC_COMM_SELF, path, ".tmp", [&](const std::string &tmp) -> PetscErrorCode {
    PetscFunctionBegin;
    FILE *fp = std::fopen(tmp.c_str(), "wb");
    PetscCheck(fp, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "Cannot write file %s (is the folder there and writable?)", tmp.c_str());
    const bool ok = write(fp);
    const int  c  = std::fclose(fp);
    PetscCheck(ok && c == 0, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "Writing %s failed (disk full?)", tmp.c_str());
    PetscFunctionReturn(0);
  }));
  PetscFunctionReturn(0);
}

PetscErrorCode WriteFileAtomic(MPI_Comm comm, const std::string &path, const std::string &text)
{
  PetscFunctionBegin;
  PetscCall(WriteStreamAtomic(comm, path, [&](FILE *fp) { return std::fwrite(text.data(), 1, text.size(), fp) == text.size(); }));
  PetscFunctionReturn(0);
}

PetscErrorCode CheckOutputPath(MPI_Comm comm, const char option[], const std::string &path)
{
  PetscMPIInt rank;
  char        why[PETSC_MAX_PATH_LEN + 128] = "";
  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  if (rank == 0) {
    const size_t      s   = path.find_last_of('/');
    const std::string dir = s == std::string::npos ? "." : s == 0 ? "/" : path.substr(0, s);
    struct stat       st;
    if (path.empty()) PetscCall(PetscSNPrintf(why, sizeof(why), "needs a file name"));
    else if (path.back() == '/') PetscCall(PetscSNPrintf(why, sizeof(why), "%s names a folder, not a file", path.c_str()));
    else if (stat(dir.c_str(), &st) != 0) PetscCall(PetscSNPrintf(why, sizeof(why), "%s: the folder %s does not exist", path.c_str(), dir.c_str()));
    else if (!S_ISDIR(st.st_mode)) PetscCall(PetscSNPrintf(why, sizeof(why), "%s: %s is not a folder", path.c_str(), dir.c_str()));
    else if (access(dir.c_str(), W_OK | X_OK) != 0) PetscCall(PetscSNPrintf(why, sizeof(why), "%s: the folder %s is not writable", path.c_str(), dir.c_str()));
    else if (stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) PetscCall(PetscSNPrintf(why, sizeof(why), "%s is a folder, not a file", path.c_str()));
    else if (stat(path.c_str(), &st) == 0 && access(path.c_str(), W_OK) != 0) PetscCall(PetscSNPrintf(why, sizeof(why), "%s exists and is not writable", path.c_str()));
  }
  PetscCallMPI(MPI_Bcast(why, sizeof(why), MPI_CHAR, 0, comm));
  PetscCheck(!why[0], comm, PETSC_ERR_FILE_OPEN, "Output file of %s cannot be written: %s", option, why);
  PetscFunctionReturn(0);
}

PetscErrorCode OptionsIntChecked(PetscOptionItems *items, const char opt[], const char text[], const char man[], PetscInt current, PetscInt *value, PetscBool *set,
                                 PetscInt lb, PetscInt ub)
{
  char      buf[256];
  PetscBool has = PETSC_FALSE;
  PetscFunctionBegin;
  PetscCall(PetscOptionsGetString(items->options, items->prefix, opt, buf, sizeof(buf), &has));
  if (has && buf[0]) {
    char *end = nullptr;
    errno     = 0;
    const long long v = std::strtoll(buf, &end, 10);
    if (end != buf && *end == 0)
      PetscCheck(errno != ERANGE && v >= (long long)lb && v <= (long long)ub, items->comm, PETSC_ERR_ARG_OUTOFRANGE,
                 "-%s%s %s is out of range: give an integer from %" PetscInt_FMT " to %" PetscInt_FMT, items->prefix ? items->prefix : "", opt + 1, buf, lb, ub);
  }
  // The bounds apply to a value given, not to the default (which may mean "unset", e.g. -1).
  PetscCall(PetscOptionsInt_Private(items, opt, text, man, current, value, set, PETSC_MIN_INT, PETSC_MAX_INT));
  PetscFunctionReturn(0);
}

namespace {

// The raw text of an array option and the values PETSc finds in it with room for one
// more than the caller's array: more than *n is refused here, not dropped.
template <class Get>
PetscErrorCode ArrayCount(PetscOptionItems *items, const char opt[], PetscInt capacity, Get get)
{
  char      raw[1024] = "";
  PetscBool set       = PETSC_FALSE;
  PetscInt  m         = capacity + 1;
  PetscFunctionBegin;
  PetscCall(PetscOptionsGetString(items->options, items->prefix, opt, raw, sizeof(raw), &set));
  if (!set || !raw[0]) PetscFunctionReturn(0);
  PetscCall(get(&m));
  PetscCheck(m <= capacity, items->comm, PETSC_ERR_ARG_SIZ, "-%s%s %s has more values than the option takes: give at most %" PetscInt_FMT, items->prefix ? items->prefix : "", opt + 1, raw,
             capacity);
  PetscFunctionReturn(0);
}

} // namespace

PetscErrorCode OptionsRealArrayChecked(PetscOptionItems *items, const char opt[], const char text[], const char man[], PetscReal value[], PetscInt *n, PetscBool *set)
{
  PetscFunctionBegin;
  PetscCall(ArrayCount(items, opt, *n, [&](PetscInt *m) {
    std::vector<PetscReal> tmp((size_t)*m);
    return PetscOptionsGetRealArray(items->options, items->prefix, opt, tmp.data(), m, NULL);
  }));
  PetscCall(PetscOptionsRealArray_Private(items, opt, text, man, value, n, set));
  PetscFunctionReturn(0);
}

PetscErrorCode OptionsIntArrayChecked(PetscOptionItems *items, const char opt[], const char text[], const char man[], PetscInt value[], PetscInt *n, PetscBool *set)
{
  char      raw[1024] = "";
  PetscBool has       = PETSC_FALSE;
  PetscFunctionBegin;
  PetscCall(ArrayCount(items, opt, *n, [&](PetscInt *m) {
    std::vector<PetscInt> tmp((size_t)*m);
    return PetscOptionsGetIntArray(items->options, items->prefix, opt, tmp.data(), m, NULL);
  }));
  // PETSc's conversion wraps integers beyond PetscInt (4294967297 -> 1): each plain entry is range-checked.
  PetscCall(PetscOptionsGetString(items->options, items->prefix, opt, raw, sizeof(raw), &has));
  for (char *tok = has ? std::strtok(raw, ",") : nullptr; tok; tok = std::strtok(nullptr, ",")) {
    char *end = nullptr;
    errno     = 0;
    const long long v = std::strtoll(tok, &end, 10);
    if (end != tok && *end == 0)
      PetscCheck(errno != ERANGE && v >= (long long)PETSC_MIN_INT && v <= (long long)PETSC_MAX_INT, items->comm, PETSC_ERR_ARG_OUTOFRANGE,
                 "-%s%s: the value %s is out of range: give integers from %" PetscInt_FMT " to %" PetscInt_FMT, items->prefix ? items->prefix : "", opt + 1, tok, (PetscInt)PETSC_MIN_INT,
                 (PetscInt)PETSC_MAX_INT);
  }
  PetscCall(PetscOptionsIntArray_Private(items, opt, text, man, value, n, set));
  PetscFunctionReturn(0);
}

PetscErrorCode OptionsStringArrayChecked(PetscOptionItems *items, const char opt[], const char text[], const char man[], char *value[], PetscInt *n, PetscBool *set)
{
  PetscFunctionBegin;
  PetscCall(ArrayCount(items, opt, *n, [&](PetscInt *m) {
    std::vector<char *> tmp((size_t)*m, nullptr);
    PetscCall(PetscOptionsGetStringArray(items->options, items->prefix, opt, tmp.data(), m, NULL));
    for (PetscInt i = 0; i < *m; ++i) PetscCall(PetscFree(tmp[i]));
    return PetscErrorCode(0);
  }));
  PetscCall(PetscOptionsStringArray_Private(items, opt, text, man, value, n, set));
  PetscFunctionReturn(0);
}

PetscErrorCode CheckUnusedOptions(MPI_Comm comm)
{
  PetscBool left_error = PETSC_FALSE;
  PetscInt  nleft      = 0;
  PetscFunctionBegin;
  PetscCall(PetscOptionsGetBool(NULL, NULL, "-options_left_error", &left_error, NULL));
  if (!left_error) PetscFunctionReturn(0);
  PetscCall(PetscOptionsAllUsed(NULL, &nleft));
  if (!nleft) PetscFunctionReturn(0);
  char      **names, **values;
  PetscInt    n;
  std::string list;
  PetscCall(PetscOptionsLeftGet(NULL, &n, &names, &values));
  for (PetscInt i = 0; i < n; ++i) list += std::string(i ? ", -" : "-") + names[i];
  PetscCall(PetscOptionsLeftRestore(NULL, &n, &names, &values));
  for (auto &d : deferred) PetscCall(PetscPrintf(comm, "%s not written: -options_left_error and an unused option\n", d.path.c_str()));
  deferred.clear();
  SETERRQ(comm, PETSC_ERR_ARG_WRONG, "-options_left_error: option%s %s %s set but never used (misspelt, or not read by the types chosen); stopped before the run. Fix or remove %s",
          n > 1 ? "s" : "", list.c_str(), n > 1 ? "were" : "was", n > 1 ? "them" : "it");
}

void RemoveLockFiles(const std::string &path); // below

namespace {
volatile std::sig_atomic_t interrupt_signal = 0;

// Temporary files in progress, removed by the exit paths below.
std::vector<std::string> &TempFiles()
{
  static std::vector<std::string> t;
  return t;
}

void RemoveTempFiles()
{
  for (const std::string &p : TempFiles()) {
    std::remove(p.c_str());
    RemoveLockFiles(p);
  }
  TempFiles().clear();
}

// The first error of the run removes the temporary files in progress (a write that
// failed leaves a broken one), then PETSc reports it as always: PETSc may end the
// program after the report without running exit handlers.
PetscErrorCode CleanUpOnError(MPI_Comm comm, int line, const char *fun, const char *file, PetscErrorCode n, PetscErrorType p, const char *mess, void *ctx)
{
  if (p == PETSC_ERROR_INITIAL) RemoveTempFiles();
  return PetscTraceBackErrorHandler(comm, line, fun, file, n, p, mess, ctx);
}

std::string output_failure;

// The size of the last allocation that failed (operator new below), for the report.
std::size_t failed_bytes = 0;

// An exception nothing caught (an allocation that failed deep in a container): said
// as a PETSc error would say it, temporary files removed, and the run ended.
[[noreturn]] void OnTerminate()
{
  const char *what = "an unknown exception";
  std::string text;
  bool        oom = false;
  try {
    if (std::exception_ptr e = std::current_exception()) std::rethrow_exception(e);
  } catch (const std::bad_alloc &) {
    oom = true;
  } catch (const std::exception &e) {
    text = e.what(), what = text.c_str();
  } catch (...) {
  }
  if (oom) {
    struct rlimit rl;
    char          lim[96] = "";
    if (getrlimit(RLIMIT_AS, &rl) == 0 && rl.rlim_cur != RLIM_INFINITY) std::snprintf(lim, sizeof lim, " under an address-space limit of %.3g GB (ulimit -v)", rl.rlim_cur / 1e9);
    std::fprintf(stderr,
                 "[0]PETSC ERROR: Out of memory: an allocation of %zu bytes (%.3g GB) failed%s. The scene does not fit this machine's memory: fewer particles (-n_particles), "
                 "coarser shapes, or more ranks\n",
                 failed_bytes, failed_bytes / 1e9, lim);
  } else std::fprintf(stderr, "[0]PETSC ERROR: Uncaught exception: %s\n", what);
  RemoveTempFiles();
  std::fflush(stderr);
  int init = 0;
  MPI_Initialized(&init);
  if (init) MPI_Abort(MPI_COMM_WORLD, oom ? PETSC_ERR_MEM : PETSC_ERR_LIB);
  std::_Exit(oom ? PETSC_ERR_MEM : PETSC_ERR_LIB);
}

__attribute__((constructor)) void InstallExitHandlers()
{
  std::set_terminate(OnTerminate);
  std::atexit(RemoveTempFiles);
}

} // namespace

void RemoveLockFiles(const std::string &path)
{
  glob_t g;
  if (glob((path + "-*-*.lock").c_str(), 0, nullptr, &g) == 0)
    for (size_t i = 0; i < g.gl_pathc; ++i) std::remove(g.gl_pathv[i]);
  globfree(&g);
}

PetscErrorCode InstallCleanUpOnError()
{
  PetscFunctionBegin;
  PetscCall(PetscPushErrorHandler(CleanUpOnError, NULL));
  PetscFunctionReturn(0);
}

void               SetOutputFailure(const std::string &message) { if (output_failure.empty()) output_failure = message; }
const std::string &OutputFailure() { return output_failure; }

namespace {
std::string quiet_message;

PetscErrorCode KeepFirstMessage(MPI_Comm, int, const char *, const char *, PetscErrorCode n, PetscErrorType p, const char *mess, void *)
{
  if (p == PETSC_ERROR_INITIAL && quiet_message.empty() && mess) quiet_message = mess;
  return n;
}
} // namespace

PetscErrorCode CallQuietly(const std::function<PetscErrorCode()> &fn, std::string *message)
{
  const std::string outer = quiet_message; // calls may nest
  quiet_message.clear();
  PetscPushErrorHandler(KeepFirstMessage, NULL);
  const PetscErrorCode ierr = fn();
  PetscPopErrorHandler();
  if (ierr && quiet_message.empty()) quiet_message = "error " + std::to_string((int)ierr);
  *message      = ierr ? quiet_message : "";
  quiet_message = outer;
  if (ierr) RemoveTempFiles(); // the first error of a run, as CleanUpOnError would
  return ierr;
}

void TempFileAdd(const std::string &path) { TempFiles().push_back(path); }
void TempFileDone(const std::string &path)
{
  auto &t = TempFiles();
  t.erase(std::remove(t.begin(), t.end(), path), t.end());
}


int  InterruptSignal() { return (int)interrupt_signal; }
void SetInterruptSignal(int sig) { interrupt_signal = sig; }

} // namespace reef

// Replaceable allocation functions: as the standard ones, but the size of a request
// that fails is kept for the out-of-memory report above.
void *operator new(std::size_t n)
{
  if (void *p = std::malloc(n ? n : 1)) return p;
  reef::failed_bytes = n;
  throw std::bad_alloc();
}
void *operator new[](std::size_t n) { return ::operator new(n); }
void  operator delete(void *p) noexcept { std::free(p); }
void  operator delete[](void *p) noexcept { std::free(p); }
void  operator delete(void *p, std::size_t) noexcept { std::free(p); }
void  operator delete[](void *p, std::size_t) noexcept { std::free(p); }
