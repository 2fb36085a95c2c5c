// The files of a run: every input and output named by a file option that the
// program's parts registered (FileOptionRegister), checked before any work
// (folders there and writable, inputs there, no two of them the same file), and
// the temporary files to remove on exit. Sys knows no option by name.
#include <reef/sys.hpp>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <sys/stat.h>
#include <unistd.h>

namespace reef {

namespace {

using Role = FileRole;

// The file options programs registered (an option a program does not have is simply
// not set), in registration order.
std::vector<FileOption> &FileOptions()
{
  static std::vector<FileOption> t;
  return t;
}

struct RunFile {
  std::string option, path;
  Role        role;
};

// Whether output `out` may be the same file as input `in` (FileOption::may_replace).
bool MayReplace(const std::string &out, const std::string &in)
{
  for (const FileOption &o : FileOptions())
    if (o.option == out && !o.may_replace.empty() && o.may_replace == in) return true;
  return false;
}

// The files one option names.
std::vector<RunFile> Files(const FileOption &o, const std::string &value)
{
  std::vector<RunFile> f;
  if (o.role == Role::Prefix) {
    for (const std::string &s : o.beside) f.push_back({o.option, value + s, Role::Out});
    return f;
  }
  std::string path = value;
  if (o.role == Role::In) { // FILE.h5:/dataset or FILE.h5:/group (-input, -shape_ls_file)
    struct stat st;
    const size_t c = path.find(':');
    if (c != std::string::npos && stat(path.c_str(), &st) != 0) path = path.substr(0, c);
  }
  f.push_back({o.option, path, o.role});
  for (const std::string &s : o.beside) f.push_back({o.option, path + s, o.role == Role::InOut ? Role::InOut : Role::Out});
  if (!o.ext_to.empty()) { // a sidecar: the extension replaced (appended when absent)
    const size_t dot = o.ext_from.empty() ? std::string::npos : path.rfind(o.ext_from);
    f.push_back({o.option, (dot != std::string::npos ? path.substr(0, dot) : path) + o.ext_to, Role::Out});
  }
  return f;
}

// A name for the file that two spellings of it share: device and inode when it
// exists, else its folder's real path and its own name.
std::string FileIdentity(const std::string &path)
{
  struct stat st;
  char        buf[PETSC_MAX_PATH_LEN + 64];
  if (stat(path.c_str(), &st) == 0) {
    std::snprintf(buf, sizeof buf, "inode %llu:%llu", (unsigned long long)st.st_dev, (unsigned long long)st.st_ino);
    return buf;
  }
  const size_t      s    = path.find_last_of('/');
  const std::string dir  = s == std::string::npos ? "." : s == 0 ? "/" : path.substr(0, s);
  const std::string base = s == std::string::npos ? path : path.substr(s + 1);
  char             *real = realpath(dir.c_str(), nullptr);
  std::string       id   = std::string(real ? real : dir.c_str()) + "/" + base;
  std::free(real);
  return id;
}

// Why the run cannot use its files ("" if it can), on the rank that checks.
std::string CheckRunFiles(std::vector<RunFile> &files)
{
  for (const RunFile &f : files) {
    struct stat st;
    if (f.role == Role::In && stat(f.path.c_str(), &st) != 0) return f.option + " " + f.path + " does not exist (an input of this run)";
    if (f.role == Role::In && access(f.path.c_str(), R_OK) != 0) return f.option + " " + f.path + ": the file is not readable";
  }
  std::vector<std::string> id(files.size());
  for (size_t i = 0; i < files.size(); ++i) id[i] = FileIdentity(files[i].path);
  for (size_t i = 0; i < files.size(); ++i)
    for (size_t j = i + 1; j < files.size(); ++j) {
      const RunFile &a = files[i], &b = files[j];
      if (id[i] != id[j] || a.option == b.option) continue;
      const bool a_out = a.role != Role::In, b_out = b.role != Role::In;
      if (!a_out && !b_out) continue; // two inputs may be one file
      // An output that is replaced whole, atomically, may be the input it continues from (a restart's checkpoint).
      if (MayReplace(a.option, b.option) || MayReplace(b.option, a.option)) continue;
      const RunFile &in = a_out ? b : a, &out = a_out ? a : b;
      if (!a_out || !b_out)
        return out.option + " " + out.path + " is the input file " + in.option + " " + in.path + " of this run: writing it would destroy it. Give " + out.option +
               " a file of its own";
      return a.option + " " + a.path + " and " + b.option + " " + b.path + " name the same file: one output would overwrite the other. Give each output a file of its own";
    }
  return "";
}

} // namespace

PetscErrorCode FileOptionRegister(const FileOption &o)
{
  PetscFunctionBegin;
  PetscCheck(!o.option.empty() && o.option[0] == '-', PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "A file option is named with its dash, got \"%s\"", o.option.c_str());
  PetscCheck(o.role != Role::Prefix || !o.beside.empty(), PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "File option %s names a prefix but no file under it", o.option.c_str());
  for (FileOption &x : FileOptions())
    if (x.option == o.option) { // two parts of a program that read one option: the same files
      PetscCallCXX(x = o);
      PetscFunctionReturn(0);
    }
  PetscCallCXX(FileOptions().push_back(o));
  PetscFunctionReturn(0);
}

PetscErrorCode FileOptionRegister(const std::string &option, FileRole role, const std::vector<std::string> &beside, const std::string &ext_from, const std::string &ext_to,
                                  const std::string &may_replace)
{
  FileOption o;
  PetscFunctionBegin;
  PetscCallCXX(o.option = option);
  o.role = role;
  PetscCallCXX(o.beside = beside);
  PetscCallCXX(o.ext_from = ext_from);
  PetscCallCXX(o.ext_to = ext_to);
  PetscCallCXX(o.may_replace = may_replace);
  PetscCall(FileOptionRegister(o));
  PetscFunctionReturn(0);
}

PetscErrorCode FirstMessage(MPI_Comm comm, const std::string &mine, std::string *first)
{
  PetscMPIInt rank, size, who;
  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscMPIInt me = mine.empty() ? size : rank;
  PetscCallMPI(MPI_Allreduce(&me, &who, 1, MPI_INT, MPI_MIN, comm));
  if (who == size) {
    first->clear();
    PetscFunctionReturn(0);
  }
  long long n = rank == who ? (long long)mine.size() : 0;
  PetscCallMPI(MPI_Bcast(&n, 1, MPI_LONG_LONG, who, comm));
  PetscCallCXX(*first = rank == who ? mine : std::string((size_t)n, ' '));
  PetscCallMPI(MPI_Bcast(&(*first)[0], (int)n, MPI_CHAR, who, comm));
  PetscFunctionReturn(0);
}

PetscErrorCode CheckOutputOptions(MPI_Comm comm)
{
  std::vector<RunFile> files;
  char                 buf[PETSC_MAX_PATH_LEN];
  PetscBool            set;
  PetscMPIInt          rank;
  PetscFunctionBegin;
  for (const FileOption &o : FileOptions()) {
    buf[0] = 0;
    PetscCall(PetscOptionsGetString(NULL, NULL, o.option.c_str(), buf, sizeof(buf), &set));
    if (!set) continue;
    if (o.role != Role::In) PetscCall(CheckOutputPath(comm, o.option.c_str(), o.role == Role::Prefix ? std::string(buf) + o.beside[0] : std::string(buf)));
    if (buf[0]) PetscCallCXX(for (RunFile &f : Files(o, buf)) files.push_back(f));
  }
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  std::string why;
  if (rank == 0) PetscCallCXX(why = CheckRunFiles(files));
  long long n = (long long)why.size();
  PetscCallMPI(MPI_Bcast(&n, 1, MPI_LONG_LONG, 0, comm));
  why.resize((size_t)n);
  if (n) PetscCallMPI(MPI_Bcast(&why[0], (int)n, MPI_CHAR, 0, comm));
  PetscCheck(why.empty(), comm, PETSC_ERR_FILE_OPEN, "The files of this run do not fit together: %s", why.c_str());
  // What a run killed while writing these outputs left (kill -9 runs no code): its
  // temporary files and Open MPI's lock files beside them.
  if (rank == 0)
    for (const RunFile &f : files) {
      if (f.role == Role::In) continue;
      std::remove((f.path + ".tmp").c_str());
      RemoveLockFiles(f.path);
      RemoveLockFiles(f.path + ".tmp");
    }
  PetscFunctionReturn(0);
}

} // namespace reef
