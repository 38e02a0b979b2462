// PETSc objects created and destroyed, per class, counted through the public object hooks of
// petsclog.h (PetscLogPHC and PetscLogPHD, which PetscHeaderCreate and PetscHeaderDestroy call),
// chained to any hook set before; and event counts through PetscLogEventGetPerfInfo. Public API
// only: no private header of one PETSc version.
#pragma once
#include <petsclog.h>
#include <petscsys.h>

#include <map>
#include <vector>

namespace caldera::testing {

namespace detail {
inline PetscErrorCode (*previousCreate)(PetscObject) = nullptr;
inline PetscErrorCode (*previousDestroy)(PetscObject) = nullptr;
inline std::map<PetscClassId, long> created, destroyed;

inline PetscErrorCode onCreate(PetscObject o) {
  PetscClassId id;
  PetscCall(PetscObjectGetClassId(o, &id));
  ++created[id];
  return previousCreate ? previousCreate(o) : 0;
}
inline PetscErrorCode onDestroy(PetscObject o) {
  PetscClassId id;
  PetscCall(PetscObjectGetClassId(o, &id));
  ++destroyed[id];
  return previousDestroy ? previousDestroy(o) : 0;
}
}  // namespace detail

// Starts counting (once per process; objects created before are not seen) and turns on PETSc's
// default event log, which PetscLogEventGetPerfInfo reads.
inline void countPetscObjects() {
  static const bool once = [] {
    PetscLogDefaultBegin();
    detail::previousCreate = PetscLogPHC;
    detail::previousDestroy = PetscLogPHD;
    PetscLogPHC = detail::onCreate;
    PetscLogPHD = detail::onDestroy;
    return true;
  }();
  (void)once;
}

inline long petscCreated(PetscClassId id) { return detail::created[id]; }
inline long petscDestroyed(PetscClassId id) { return detail::destroyed[id]; }
// Objects of the class alive now (among those created since countPetscObjects).
inline long petscLive(PetscClassId id) { return petscCreated(id) - petscDestroyed(id); }

// How often the PETSc event (by name, e.g. "KSPSolve") ran, summed over the given log stages.
inline long eventCount(const char* event, const std::vector<PetscLogStage>& stages) {
  PetscLogEvent e;
  if (PetscLogEventGetId(event, &e)) return -1;
  long n = 0;
  for (PetscLogStage s : stages) {
    PetscEventPerfInfo info;
    if (PetscLogEventGetPerfInfo(s, e, &info)) return -1;
    n += info.count;
  }
  return n;
}

}  // namespace caldera::testing
