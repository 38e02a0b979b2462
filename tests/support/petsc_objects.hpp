// PETSc objects created and destroyed, per class, counted through the public object hooks of
// petsclog.h (PetscLogPHC and PetscLogPHD, which PetscHeaderCreate and PetscHeaderDestroy call),
// chained to any hook set before; and event counts through the event hooks (PetscLogPLB and
// PetscLogPLE, which PetscLogEventBegin and End call), chained the same way. Public API only: no
// private header of one PETSc version. (PetscLogEventGetPerfInfo is no way to count: a stage's
// entry for an event that never ran in it is uninitialised memory in PETSc 3.18.)
#pragma once
#include <petsclog.h>
#include <petscsys.h>

#include <map>

namespace caldera::testing {

namespace detail {
inline PetscErrorCode (*previousCreate)(PetscObject) = nullptr;
inline PetscErrorCode (*previousDestroy)(PetscObject) = nullptr;
inline std::map<PetscClassId, long> created, destroyed;
inline PetscErrorCode (*previousBegin)(PetscLogEvent, int, PetscObject, PetscObject, PetscObject, PetscObject) = nullptr;
inline PetscErrorCode (*previousEnd)(PetscLogEvent, int, PetscObject, PetscObject, PetscObject, PetscObject) = nullptr;
inline std::map<PetscLogEvent, long> begun, depth;  // outermost begins, as PETSc's own count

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
inline PetscErrorCode onBegin(PetscLogEvent e, int t, PetscObject o1, PetscObject o2, PetscObject o3, PetscObject o4) {
  if (depth[e]++ == 0) ++begun[e];
  return previousBegin ? previousBegin(e, t, o1, o2, o3, o4) : 0;
}
inline PetscErrorCode onEnd(PetscLogEvent e, int t, PetscObject o1, PetscObject o2, PetscObject o3, PetscObject o4) {
  --depth[e];
  return previousEnd ? previousEnd(e, t, o1, o2, o3, o4) : 0;
}
}  // namespace detail

// Starts counting objects and events (once per process; those before are not seen), with PETSc's
// default event log on (the event hooks run only while a log is).
inline void countPetscObjects() {
  static const bool once = [] {
    PetscLogDefaultBegin();
    detail::previousCreate = PetscLogPHC;
    detail::previousDestroy = PetscLogPHD;
    PetscLogPHC = detail::onCreate;
    PetscLogPHD = detail::onDestroy;
    detail::previousBegin = PetscLogPLB;
    detail::previousEnd = PetscLogPLE;
    PetscLogPLB = detail::onBegin;
    PetscLogPLE = detail::onEnd;
    return true;
  }();
  (void)once;
}

inline long petscCreated(PetscClassId id) { return detail::created[id]; }
inline long petscDestroyed(PetscClassId id) { return detail::destroyed[id]; }
// Objects of the class alive now (among those created since countPetscObjects).
inline long petscLive(PetscClassId id) { return petscCreated(id) - petscDestroyed(id); }

// How often the PETSc event (by name, e.g. "KSPSolve") ran since countPetscObjects, in any log
// stage (a begin inside another of the same event not counted, as in PETSc's log).
inline long eventCount(const char* event) {
  PetscLogEvent e;
  if (PetscLogEventGetId(event, &e)) return -1;
  return detail::begun[e];
}

}  // namespace caldera::testing
