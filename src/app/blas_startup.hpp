#pragma once
// Included by the main file of every qrl tool (never by the library, whose users choose for
// themselves): the tool runs with OPENBLAS_NUM_THREADS=1 from its first instruction on.
//
// Why: OpenBLAS starts one worker thread per core when it is loaded, and each at once takes a
// 128 MiB buffer; under an address-space limit (ulimit -v) a buffer that cannot be had is asked
// for again forever (blas_memory_alloc), at full CPU, and exit() then waits for that thread for
// ever too. Without a limit the workers still spin a while at start (CPU beyond --threads). qrl
// keeps BLAS on one thread anyway (linalg/cholmod_factor.cpp), so the workers only cost. Only
// the environment at load time stops them, and setenv() before that is lost: glibc resets the
// environment from the original envp when libc initialises. So the function below, run from the
// executable's .preinit_array before any library initialiser, executes the program again at once
// with the variable set (one exec, a millisecond). If that exec fails the tool goes on as before.
#include <unistd.h>

#include <climits>
#include <cstdlib>
#include <cstring>

namespace qrl::internal {

static void reexec_with_single_threaded_blas(int, char** argv, char** envp) {
  static const char kSetting[] = "OPENBLAS_NUM_THREADS=1";
  constexpr std::size_t kName = sizeof "OPENBLAS_NUM_THREADS=" - 1;
  if (argv == nullptr || envp == nullptr) return;
  std::size_t n = 0;
  for (; envp[n] != nullptr; ++n)
    if (std::strcmp(envp[n], kSetting) == 0) return;
  char** env = static_cast<char**>(std::malloc((n + 2) * sizeof(char*)));
  if (env == nullptr) return;
  std::size_t k = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (std::strncmp(envp[i], kSetting, kName) != 0) env[k++] = envp[i];
  env[k++] = const_cast<char*>(kSetting);
  env[k] = nullptr;
  // By its real path, not /proc/self/exe, so that the process keeps its name (ps, top).
  static char path[PATH_MAX];
  const ssize_t length = ::readlink("/proc/self/exe", path, sizeof path - 1);
  if (length > 0) {
    path[length] = '\0';
    ::execve(path, argv, env);
  }
  std::free(env);
}

__attribute__((section(".preinit_array"), used)) static void (*const kSingleThreadedBlas)(
    int, char**, char**) = &reexec_with_single_threaded_blas;

}  // namespace qrl::internal
