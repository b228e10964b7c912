// set_blas_threads(): pins the BLAS under the solvers (MUMPS inside Ipopt) to a number of threads.
//
// Debian's libblas.so.3 / liblapack.so.3 alternatives point to OpenBLAS (pthread build) by
// default, which starts one helper thread per core when it loads. On a small or shared machine
// those threads spin on sched_yield while the main thread factorizes KKT systems of a few dozen
// rows, which makes solves slower and, because OpenBLAS splits its reductions differently with
// more threads, changes rounding and therefore Ipopt's iteration counts from run to run. With one
// thread every solve is deterministic.
//
// The BLAS is found at run time (dlsym in the already loaded libraries), so this works whichever
// alternative is installed: OpenBLAS (openblas_set_num_threads), BLIS
// (bli_thread_set_num_threads), MKL (MKL_Set_Num_Threads); with the reference BLAS, which has no
// threads, it does nothing. Setting OPENBLAS_NUM_THREADS=1 in the environment before the process
// starts has the same effect for OpenBLAS (it is read when the library loads, before main, so
// setting it from inside the program is too late).
#pragma once

#include <dlfcn.h>

namespace flatquad {

/// What set_blas_threads() found to control.
enum class BlasThreadControl {
  kNone,      ///< no known threaded BLAS is loaded (e.g. the reference BLAS): nothing to do
  kOpenBlas,  ///< openblas_set_num_threads
  kBlis,      ///< bli_thread_set_num_threads
  kMkl,       ///< MKL_Set_Num_Threads
};

inline const char* to_string(BlasThreadControl c) {
  switch (c) {
    case BlasThreadControl::kNone:
      return "none";
    case BlasThreadControl::kOpenBlas:
      return "openblas";
    case BlasThreadControl::kBlis:
      return "blis";
    case BlasThreadControl::kMkl:
      return "mkl";
  }
  return "unknown";
}

/// Sets the number of threads of the loaded BLAS to `threads` (>= 1; smaller values mean 1).
/// Call it before the first solve (CLI executables do so first thing in main; library users who
/// plan on small machines or need reproducible iteration counts should do the same). Never
/// throws. Returns which BLAS was found.
inline BlasThreadControl set_blas_threads(int threads = 1) noexcept {
  if (threads < 1) threads = 1;
  using SetInt = void (*)(int);
  using SetLong = void (*)(long);  // NOLINT(google-runtime-int): BLIS's dim_t signature
  if (void* f = dlsym(RTLD_DEFAULT, "openblas_set_num_threads")) {
    reinterpret_cast<SetInt>(f)(threads);
    return BlasThreadControl::kOpenBlas;
  }
  if (void* f = dlsym(RTLD_DEFAULT, "bli_thread_set_num_threads")) {
    reinterpret_cast<SetLong>(f)(threads);
    return BlasThreadControl::kBlis;
  }
  if (void* f = dlsym(RTLD_DEFAULT, "MKL_Set_Num_Threads")) {
    reinterpret_cast<SetInt>(f)(threads);
    return BlasThreadControl::kMkl;
  }
  return BlasThreadControl::kNone;
}

/// The number of threads the loaded BLAS uses, or 0 when it cannot be asked (see above).
inline int blas_threads() noexcept {
  using GetInt = int (*)();
  if (void* f = dlsym(RTLD_DEFAULT, "openblas_get_num_threads")) {
    return reinterpret_cast<GetInt>(f)();
  }
  return 0;
}

}  // namespace flatquad
