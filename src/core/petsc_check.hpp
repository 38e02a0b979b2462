// PETSc calls outside functions that return PetscErrorCode: a failure becomes an exception.
#pragma once
#include <petscsys.h>

#include <cctype>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace caldera {

// The specific text of the latest PETSc error ("Unable to find requested KSP type notakrylov"),
// kept by quietPetscErrors; empty while PETSc's default handler (a traceback per rank) is active.
inline std::string& lastPetscError() {
  static std::string message;
  return message;
}

// A PETSc error handler for the programs: it prints nothing and keeps the message, so that the
// error reaches the user once, as one line, through the exception CALDERA_PETSC throws.
// Install with PetscPushErrorHandler(caldera::quietPetscErrors, nullptr).
inline PetscErrorCode quietPetscErrors(MPI_Comm, int, const char*, const char*, PetscErrorCode n,
                                       PetscErrorType p, const char* message, void*) {
  if (p == PETSC_ERROR_INITIAL) lastPetscError() = message ? message : "";
  return n;
}

// Throws Exception("<call> failed: <PETSc's message>"); a plain failure also names the source line
// (an input or numerical error is the user's to fix, the line would only be noise).
template <class Exception>
[[noreturn]] void throwPetscFailure(PetscErrorCode code, const char* call, const char* file, int line) {
  std::string detail = lastPetscError();
  lastPetscError().clear();
  if (detail.empty()) {
    const char* text = nullptr;
    if (PetscErrorMessage(code, &text, nullptr)) text = nullptr;  // then "unknown error"
    detail = text ? text : "unknown error";
  }
  std::string oneLine;  // PETSc's messages can span lines (and indent them); the user gets one
  for (char c : detail)
    if (!std::isspace(static_cast<unsigned char>(c))) oneLine += c;
    else if (!oneLine.empty() && oneLine.back() != ' ') oneLine += ' ';
  detail = oneLine;
  std::string what = std::string(call) + " failed: " + detail;
  if (std::is_same_v<Exception, std::runtime_error>) what += std::string(" (") + file + ":" + std::to_string(line) + ")";
  throw Exception(what);
}

[[noreturn]] inline void throwMpiFailure(int code, const char* call, const char* file, int line) {
  char text[MPI_MAX_ERROR_STRING] = "";
  int len = 0;
  if (MPI_Error_string(code, text, &len) != MPI_SUCCESS) len = 0;
  throw std::runtime_error(std::string("MPI error in ") + call + ": " + std::string(text, static_cast<std::size_t>(len)) +
                           " (" + file + ":" + std::to_string(line) + ")");
}

}  // namespace caldera

// A failed call throws Exception: std::runtime_error, or caldera::InputError for the calls that
// read the user's options, caldera::NumericalError for a solve.
#define CALDERA_PETSC_AS(Exception, call)                                                   \
  do {                                                                                      \
    PetscErrorCode caldera_ierr_ = (call);                                                  \
    if (caldera_ierr_) caldera::throwPetscFailure<Exception>(caldera_ierr_, #call, __FILE__, __LINE__); \
  } while (0)

#define CALDERA_PETSC(call) CALDERA_PETSC_AS(std::runtime_error, call)

// MPI calls: on a communicator with MPI_ERRORS_RETURN (core/communicator.hpp) a failure returns
// its code, which becomes a std::runtime_error naming the call, MPI's message and the source line.
#define CALDERA_MPI(call)                                                                   \
  do {                                                                                      \
    int caldera_mpierr_ = (call);                                                           \
    if (caldera_mpierr_ != MPI_SUCCESS) caldera::throwMpiFailure(caldera_mpierr_, #call, __FILE__, __LINE__); \
  } while (0)
