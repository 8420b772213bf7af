#pragma once
// Included by the main file of every qrl tool (never by the library, whose users choose for
// themselves): the tool runs from its first instruction on with
//   OPENBLAS_NUM_THREADS=1            and, unless the user set GLIBC_TUNABLES,
//   GLIBC_TUNABLES=glibc.malloc.hugetlb=1.
//
// Why single-threaded BLAS: OpenBLAS starts one worker thread per core when it is loaded, and each
// at once takes a 128 MiB buffer; under an address-space limit (ulimit -v) a buffer that cannot be
// had is asked for again forever (blas_memory_alloc), at full CPU, and exit() then waits for that
// thread for ever too. Without a limit the workers still spin a while at start (CPU beyond
// --threads). qrl keeps BLAS on one thread anyway (linalg/cholmod_factor.cpp), so the workers only
// cost.
//
// Why huge pages: a solve touches hundreds of MB of fresh memory (H alone is 94 MB at N = 20), and
// on these machines the kernel's first-touch fault of each 4 KiB page costs ~3 µs: 58 700 faults,
// 0.17 s of the 1.46 s of an N = 20 run. The tunable makes glibc's malloc ask for transparent huge
// pages (madvise(MADV_HUGEPAGE) on its mappings, which the kernel's default "madvise" THP mode
// honours): 4 700 faults and 1.29 s, with the same bits (where memory comes from changes no
// arithmetic). A GLIBC_TUNABLES of the user's own is left as it is.
//
// Only the environment at load time counts, and setenv() before that is lost: glibc reads its
// tunables and resets the environment from the original envp when libc initialises. So the
// function below, run from the executable's .preinit_array before any library initialiser,
// executes the program again at once with the variables set (one exec, a millisecond). If that
// exec fails the tool goes on as before.
#include <unistd.h>

#include <climits>
#include <cstdlib>
#include <cstring>

namespace qrl::internal {

static void reexec_with_startup_environment(int, char** argv, char** envp) {
  static const char kBlas[] = "OPENBLAS_NUM_THREADS=1";
  static const char kTunables[] = "GLIBC_TUNABLES=glibc.malloc.hugetlb=1";
  constexpr std::size_t kBlasName = sizeof "OPENBLAS_NUM_THREADS=" - 1;
  constexpr std::size_t kTunablesName = sizeof "GLIBC_TUNABLES=" - 1;
  if (argv == nullptr || envp == nullptr) return;
  bool blas_set = false, tunables_set = false;
  std::size_t n = 0;
  for (; envp[n] != nullptr; ++n) {
    if (std::strcmp(envp[n], kBlas) == 0) blas_set = true;
    if (std::strncmp(envp[n], kTunables, kTunablesName) == 0) tunables_set = true;
  }
  if (blas_set && tunables_set) return;
  char** env = static_cast<char**>(std::malloc((n + 3) * sizeof(char*)));
  if (env == nullptr) return;
  std::size_t k = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (std::strncmp(envp[i], kBlas, kBlasName) != 0) env[k++] = envp[i];
  env[k++] = const_cast<char*>(kBlas);
  if (!tunables_set) env[k++] = const_cast<char*>(kTunables);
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

__attribute__((section(".preinit_array"), used)) static void (*const kStartupEnvironment)(
    int, char**, char**) = &reexec_with_startup_environment;

}  // namespace qrl::internal
