#include <reef/summary.hpp>

#include <cmath>

namespace reef {

// JSON has no NaN or infinity: a non-finite result is an error, not a silent "null".
static PetscErrorCode CheckFinite(const json &j, const std::string &path)
{
  PetscFunctionBegin;
  if (j.is_number_float()) PetscCheck(std::isfinite(j.get<double>()), PETSC_COMM_SELF, PETSC_ERR_FP, "Summary value %s is not finite", path.c_str());
  else if (j.is_object())
    for (auto it = j.begin(); it != j.end(); ++it) PetscCall(CheckFinite(*it, path + "." + it.key()));
  else if (j.is_array())
    for (size_t i = 0; i < j.size(); ++i) PetscCall(CheckFinite(j[i], path + "[" + std::to_string(i) + "]"));
  PetscFunctionReturn(0);
}

PetscErrorCode SummaryWrite(MPI_Comm comm, const json &j)
{
  char      file[PETSC_MAX_PATH_LEN];
  PetscBool set;
  PetscFunctionBegin;
  PetscCall(PetscOptionsGetString(NULL, NULL, "-summary", file, sizeof(file), &set));
  if (!set) PetscFunctionReturn(0);
  PetscCheck(file[0], comm, PETSC_ERR_ARG_WRONG, "-summary needs a file name");
  json out = j;
  // A run stopped by SIGTERM/SIGINT still writes its summary, marked incomplete.
  out["complete"] = InterruptSignal() == 0 && OutputFailure().empty() && out.value("complete", true); // a driver may say it stopped early on purpose
  if (InterruptSignal()) out["stopped_by_signal"] = InterruptSignal();
  if (!OutputFailure().empty()) out["output_error"] = OutputFailure();
  PetscCall(CheckFinite(out, "summary"));
  std::string text;
  PetscCallCXX(text = out.dump(2) + "\n");
  PetscCall(WriteFileAtFinalize(comm, file, text));
  PetscFunctionReturn(0);
}

} // namespace reef
