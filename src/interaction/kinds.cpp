// The shape-kind registry and the (SDF owner kind, node owner kind) pair table
// (include/reef/private/narrowphase.hpp).
#include <reef/private/narrowphase.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace reef {

namespace {

struct KindTable {
  std::vector<ShapeKindOps>   ops;   // by kind id; an id never registered has no kernel
  std::vector<std::string>    names; // by kind id ("": unregistered)
  // Further rows of the pair tables, (owner, nodes) -> kernel and (a, b) -> exact pair.
  std::vector<std::pair<std::pair<int, int>, IntrudeKernelFn>> pair;
  std::vector<std::pair<std::pair<int, int>, ExactPairFn>>     exact;
};

KindTable &Kinds()
{
  static KindTable t;
  return t;
}

// Sets the row of key in a pair table (a row registered again is replaced).
template <class Fn>
PetscErrorCode SetPairRow(std::vector<std::pair<std::pair<int, int>, Fn>> &rows, std::pair<int, int> key, Fn fn)
{
  PetscFunctionBegin;
  for (auto &r : rows)
    if (r.first == key) {
      r.second = fn;
      PetscFunctionReturn(0);
    }
  PetscCallCXX(rows.push_back({key, fn}));
  PetscFunctionReturn(0);
}

// The first id ShapeKindRegister hands out: the built-in kinds keep theirs.
constexpr int FIRST_FREE_KIND = (int)ShapeKind::Plane + 1;

} // namespace

PetscErrorCode NarrowPhaseRegisterKind(ShapeKind kind, const ShapeKindOps &ops)
{
  KindTable &t = Kinds();
  PetscFunctionBegin;
  PetscCheck((int)kind >= 0 && (int)kind < 1024, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Unknown shape kind %d", (int)kind);
  if ((size_t)kind >= t.ops.size()) {
    PetscCallCXX(t.ops.resize((size_t)kind + 1));
    PetscCallCXX(t.names.resize((size_t)kind + 1));
  }
  t.ops[(int)kind] = ops;
  PetscFunctionReturn(0);
}

PetscErrorCode NarrowPhaseRegisterKernel(ShapeKind kind, IntrudeKernelFn fn)
{
  ShapeKindOps ops;
  ops.kernel = fn;
  return NarrowPhaseRegisterKind(kind, ops);
}

PetscErrorCode ShapeKindRegister(const char name[], const ShapeKindOps &ops, ShapeKind *kind)
{
  KindTable &t = Kinds();
  PetscFunctionBegin;
  PetscCheck(name && name[0], PETSC_COMM_SELF, PETSC_ERR_ARG_NULL, "A shape kind needs a name");
  for (size_t k = 0; k < t.names.size(); ++k)
    if (t.names[k] == name) { // registered again (a second initialisation): the same id, new operations
      t.ops[k] = ops;
      *kind    = (ShapeKind)k;
      PetscFunctionReturn(0);
    }
  const int id = std::max((int)t.ops.size(), FIRST_FREE_KIND);
  PetscCall(NarrowPhaseRegisterKind((ShapeKind)id, ops));
  PetscCallCXX(t.names[id] = name);
  *kind = (ShapeKind)id;
  PetscFunctionReturn(0);
}

PetscErrorCode NarrowPhaseRegisterPair(ShapeKind owner, ShapeKind nodes, IntrudeKernelFn fn) { return SetPairRow(Kinds().pair, {(int)owner, (int)nodes}, fn); }

PetscErrorCode NarrowPhaseRegisterExactPair(ShapeKind a, ShapeKind b, ExactPairFn fn) { return SetPairRow(Kinds().exact, {(int)a, (int)b}, fn); }

PetscInt ShapeKindCount() { return (PetscInt)Kinds().ops.size(); }

const ShapeKindOps &NarrowPhaseKindOps(ShapeKind kind)
{
  static const ShapeKindOps none;
  const KindTable &t = Kinds();
  return (int)kind >= 0 && (size_t)kind < t.ops.size() ? t.ops[(int)kind] : none;
}

IntrudeKernelFn NarrowPhaseGetKernel(ShapeKind kind) { return NarrowPhaseKindOps(kind).kernel; }

bool ShapeKindIsotropic(ShapeKind kind) { return NarrowPhaseKindOps(kind).isotropic; }

IntrudeKernelFn NarrowPhasePairKernel(ShapeKind owner, ShapeKind nodes)
{
  for (const auto &r : Kinds().pair)
    if (r.first == std::make_pair((int)owner, (int)nodes)) return r.second;
  return NarrowPhaseGetKernel(owner);
}

ExactPairFn NarrowPhaseExactPair(ShapeKind a, ShapeKind b)
{
  for (const auto &r : Kinds().exact)
    if (r.first == std::make_pair((int)a, (int)b)) return r.second;
  return a == b ? NarrowPhaseKindOps(a).exact_pair : nullptr;
}

PetscErrorCode NarrowReachFromOptions(MPI_Comm comm, NarrowReach *r)
{
  PetscFunctionBegin;
  PetscOptionsBegin(comm, NULL, "Narrow-phase node lists (-narrow_coherence)", "Sim");
  PetscCall(PetscOptionsReal("-narrow_reach_steps", "Steps of relative motion a pair's node list is made for", "Sim", r->steps, &r->steps, NULL));
  PetscCall(PetscOptionsReal("-narrow_reach_floor", "Least reach of a new list, a fraction of the bounding radius", "Sim", r->floor, &r->floor, NULL));
  PetscCall(PetscOptionsReal("-narrow_reach_cap", "Largest reach of a list, a fraction of the bounding radius", "Sim", r->cap, &r->cap, NULL));
  PetscOptionsEnd();
  PetscCheck(r->steps > 0 && std::isfinite(r->steps), comm, PETSC_ERR_ARG_OUTOFRANGE, "-narrow_reach_steps must be a positive number of steps, got %g", r->steps);
  PetscCheck(r->floor > 0 && r->floor <= r->cap && r->cap <= 1, comm, PETSC_ERR_ARG_OUTOFRANGE,
             "-narrow_reach_floor and -narrow_reach_cap are fractions of the bounding radius with 0 < floor <= cap <= 1, got %g and %g", r->floor, r->cap);
  PetscFunctionReturn(0);
}

} // namespace reef
