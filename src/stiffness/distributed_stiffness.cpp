// The distributed static solver's door (issue 17): PETSc lives in a module of its own (qrl_petsc.so,
// stiffness/petsc_module/), loaded here on the first call, so that every other run of a tool, and
// every program that links qrl, starts without PETSc's ~100 shared libraries.
#include "stiffness/distributed_stiffness.hpp"

#include <dlfcn.h>

#include <cstdlib>
#include <mutex>
#include <string>

#include "parallel/ranks.hpp"
#include "qrl/error.hpp"

namespace qrl::internal {

namespace {

using SolveEntry = void (*)(const QrlParameters*, int, const StaticOptions*, SpringCounts*, StiffnessResult*);
using FinalizeEntry = void (*)();

struct PetscModule {
  SolveEntry solve = nullptr;
  FinalizeEntry finalize = nullptr;
  std::string error;  // why it could not be loaded
};

// Where the module is: $QRL_PETSC_MODULE, else this build's copy, else the installed one.
PetscModule load_module() {
  PetscModule module;
#ifdef QRL_PETSC_MODULE
  std::string tried;
  const char* from_environment = std::getenv("QRL_PETSC_MODULE");
  for (const char* path : {from_environment, QRL_PETSC_MODULE, QRL_PETSC_MODULE_INSTALLED}) {
    if (path == nullptr || *path == '\0') continue;
    void* handle = ::dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (handle == nullptr) {
      const char* why = ::dlerror();
      tried += std::string(tried.empty() ? "" : "; ") + (why ? why : path);
      continue;
    }
    module.solve = reinterpret_cast<SolveEntry>(::dlsym(handle, "qrl_petsc_static_stiffness"));
    module.finalize = reinterpret_cast<FinalizeEntry>(::dlsym(handle, "qrl_petsc_finalize"));
    if (module.solve != nullptr && module.finalize != nullptr) return module;
    tried += std::string(tried.empty() ? "" : "; ") + path + ": not qrl's PETSc module";
    module = PetscModule();
  }
  module.error = "--solver petsc: cannot load qrl's PETSc module (" + tried +
                 "); set QRL_PETSC_MODULE to the path of qrl_petsc.so";
#else
  module.error = "--solver petsc: this qrl was built without PETSc (install libpetsc-real-dev and rebuild)";
#endif
  return module;
}

const PetscModule& petsc_module() {
  static const PetscModule module = [] {
    PetscModule loaded = load_module();
    if (loaded.finalize != nullptr) run_before_mpi_ends(loaded.finalize);
    return loaded;
  }();
  return module;
}

}  // namespace

StiffnessResult distributed_static_stiffness(const QrlParameters& lattice, int realization,
                                             const StaticOptions& options, SpringCounts* springs) {
  const PetscModule& module = petsc_module();
  // The same build on every rank finds the same module, or fails alike.
  if (module.solve == nullptr) throw Shared<InvalidInput>(module.error);
  StiffnessResult result;
  module.solve(&lattice, realization, &options, springs, &result);
  return result;
}

}  // namespace qrl::internal
