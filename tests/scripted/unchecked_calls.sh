#!/usr/bin/env bash
# No MPI, PETSc or HDF5 call in src/ and apps/ drops its error code (tests/support/unchecked_calls.py:
# a call that is a whole statement outside CALDERA_MPI, CALDERA_PETSC, PetscCall or h5::check, and
# outside a destructor). First the scanner itself, on a file with calls of every form whose verdict
# is known, so that a scanner that stopped seeing calls cannot pass.
# usage: bash unchecked_calls.sh <caldera> <source-dir>
source "$(dirname "$0")/../support/scripted.bash"
scan=$src/tests/support/unchecked_calls.py

cat > "$work/sample.cpp" <<'CPP'
int checked(MPI_Comm comm, Vec x) {
  CALDERA_MPI(MPI_Barrier(comm));
  CALDERA_PETSC(VecSet(x,
                       1.0));
  if (MPI_Barrier(comm) != MPI_SUCCESS) return 1;
  const double t = MPI_Wtime();
  h5::check(H5Fflush(file, H5F_SCOPE_GLOBAL), path, "H5Fflush");
  // MPI_Barrier(comm);   a comment
  const char* s = "MPI_Barrier(comm);";
  PetscCall(VecSet(x, 0.0));
  return 0;
}
struct Owner {
  ~Owner() { MPI_Comm_free(&comm); }
};
Other::~Other() {
  if (x) VecDestroy(&x);
}
PetscErrorCode VecThing(Vec x);
void unchecked(MPI_Comm comm, Vec x) {
  MPI_Barrier(comm);
  if (rank == 0) VecSet(x, 1.0);
  else H5Fflush(file, H5F_SCOPE_GLOBAL);
  agree(comm, [&] { PetscOptionsSetValue(nullptr, "-a", "b"); });
  (void)MPI_Comm_size(comm,
                      &size);
}
CPP
python3 "$scan" "$work/sample.cpp" > "$work/found"
expected="21 MPI_Barrier 22 VecSet 23 H5Fflush 24 PetscOptionsSetValue 25 MPI_Comm_size"
got=$(sed -E 's/^[^:]*:([0-9]+): ([A-Za-z0-9_]+).*/\1 \2/' "$work/found" | tr '\n' ' ' | sed 's/ $//')
echo "scanner on its sample: $got"
[ "$got" = "$expected" ] || { cat "$work/found"; fail "the scanner found '$got', expected '$expected'"; }

if ! python3 "$scan" "$src/src" "$src/apps" > "$work/unchecked"; then
  cat "$work/unchecked"
  fail "$(wc -l < "$work/unchecked") unchecked call(s): wrap each in CALDERA_MPI / CALDERA_PETSC (core/petsc_check.hpp) or h5::check"
fi
echo "src/ and apps/: every MPI, PETSc and HDF5 call is checked"
echo PASS
