#pragma once
// RAII owners for the SUNDIALS handles, and the one helper that checks every return code.

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_config.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>
#include <sundials/sundials_nonlinearsolver.h>

#include <cstdlib>
#include <memory>
#include <string>
#include <type_traits>

#include "liftoff/error.hpp"

namespace liftoff::detail::sundials {

/// The name of a CVODE return flag, e.g. "CV_TOO_MUCH_ACC". CVodeGetReturnFlagName returns a
/// malloc'ed string that the caller must free: one leak per failed case otherwise.
inline std::string flag_name(int flag) {
  const std::unique_ptr<char, void (*)(void*)> name(CVodeGetReturnFlagName(flag), std::free);
  return name ? std::string(name.get()) : "CV flag " + std::to_string(flag);
}

/// Throws SolverError naming the call and its flag when a setup call fails.
inline void check(int flag, const char* call) {
  if (flag < 0) throw SolverError(std::string(call) + " failed with " + flag_name(flag) + " (" + std::to_string(flag) + ")");
}

/// Throws SolverError when a constructor returned NULL.
template <class T>
T check_created(T handle, const char* call) {
  if (handle == nullptr) throw SolverError(std::string(call) + " returned NULL");
  return handle;
}

struct ContextDeleter {
  void operator()(SUNContext ctx) const { SUNContext_Free(&ctx); }
};
struct VectorDeleter {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
struct NonlinearSolverDeleter {
  void operator()(SUNNonlinearSolver s) const { SUNNonlinSolFree(s); }
};
struct MatrixDeleter {
  void operator()(SUNMatrix a) const { SUNMatDestroy(a); }
};
struct LinearSolverDeleter {
  void operator()(SUNLinearSolver s) const { SUNLinSolFree(s); }
};
struct CvodeDeleter {
  void operator()(void* mem) const { CVodeFree(&mem); }
};

/// Owns a SUNContext; declare it before every handle made from it, so that it dies last.
using Context = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter>;
/// Owns an N_Vector.
using Vector = std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorDeleter>;
/// Owns a SUNNonlinearSolver.
using NonlinearSolver = std::unique_ptr<std::remove_pointer_t<SUNNonlinearSolver>, NonlinearSolverDeleter>;
/// Owns a SUNMatrix.
using Matrix = std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixDeleter>;
/// Owns a SUNLinearSolver.
using LinearSolver = std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, LinearSolverDeleter>;
/// Owns CVODE's memory block.
using CvodeMemory = std::unique_ptr<void, CvodeDeleter>;

/// Creates a context; SUNDIALS 7 changed the communicator argument's type.
inline Context make_context() {
  SUNContext ctx = nullptr;
#if SUNDIALS_VERSION_MAJOR >= 7
  check(SUNContext_Create(SUN_COMM_NULL, &ctx), "SUNContext_Create");
#else
  check(SUNContext_Create(nullptr, &ctx), "SUNContext_Create");
#endif
  return Context(check_created(ctx, "SUNContext_Create"));
}

}  // namespace liftoff::detail::sundials
