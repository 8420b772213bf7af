#!/usr/bin/env python3
"""Issue 25: --solver petsc under valgrind's memcheck, with PETSC_OPTIONS a user might set.

  petsc_valgrind_test.py BUILD_DIR MPIEXEC VALGRIND SUPPRESSIONS

Whatever PETSC_OPTIONS holds, qrl-stiffness --solver petsc must end in a verified C (exit 0, the
JSON written), exit 4 (no convergence within the limit) or exit 2 (an option refused, named), and
never touch memory it does not own: the Lanczos arrays of CG are sized by the iteration limit at
KSPSetUp, and a limit raised after it made every long solve write past them. memcheck reports
invalid reads, writes and frees as errors (exit 99 here); the values MPI leaves uninitialised on
purpose (--undef-value-errors=no) and its leaks at exit (--leak-check=no) are not this test's
subject, and the suppressions file names what MPI and PETSc themselves do that memcheck flags.
"""
import os
import subprocess
import sys
import tempfile

BUILD, MPIEXEC, VALGRIND = os.path.abspath(sys.argv[1]), sys.argv[2], sys.argv[3]
SUPPRESSIONS = os.path.abspath(sys.argv[4])
VALGRIND_ERROR = 99
# The tools re-execute themselves at start unless these two are set (app/process_startup.hpp):
# the new image would run outside valgrind.
ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
           OMPI_MCA_rmaps_base_oversubscribe="1", OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1",
           GLIBC_TUNABLES="glibc.malloc.hugetlb=1")
MEMCHECK = [VALGRIND, "--error-exitcode=%d" % VALGRIND_ERROR, "--undef-value-errors=no", "--leak-check=no",
            "--suppressions=" + SUPPRESSIONS, "-q"]
# (ranks (0: no launcher), PETSC_OPTIONS, the exit codes allowed, what the message must name)
CASES = [
    (0, "", {0}, None),
    (0, "-ksp_max_it 1", {4}, "-ksp_max_it"),    # used to abort with free(): invalid next size
    (0, "-pc_type none", {0}, None),             # used to crash (a long solve past the arrays)
    (0, "-ksp_type fcg", {2}, "-ksp_type fcg"),  # crashed (PETSc's FCG in CG's Lanczos routine)
    (0, "-ksp_norm_type none", {2}, "-ksp_norm_type none"),  # called the stable lattice unstable
    (2, "-pc_type jacobi -ksp_max_it 5", {4}, "-ksp_max_it"),  # a rank crashed in PetscFinalize
]
failures = []

with tempfile.TemporaryDirectory() as top:
    # All at once (each mostly waits on valgrind's start-up of PETSc and MPI), then checked in order.
    started = []
    for n, (ranks, options, allowed, named) in enumerate(CASES):
        d = os.path.join(top, str(n))
        os.mkdir(d)
        launcher = [] if ranks == 0 else [MPIEXEC, "-n", str(ranks), "--oversubscribe"]
        command = launcher + MEMCHECK + [os.path.join(BUILD, "qrl-stiffness"), "--cells", "3",
                                         "--realizations", "1", "--solver", "petsc", "--json", "out.json", "-q"]
        started.append(subprocess.Popen(command, cwd=d, env=dict(ENV, PETSC_OPTIONS=options), text=True,
                                        stdout=subprocess.PIPE, stderr=subprocess.PIPE))
    for n, ((ranks, options, allowed, named), process) in enumerate(zip(CASES, started)):
        _, err = process.communicate(timeout=300)
        what = f"PETSC_OPTIONS='{options}' on {max(ranks, 1)} rank(s)"
        written = os.path.exists(os.path.join(top, str(n), "out.json"))
        if process.returncode not in allowed:
            failures.append(f"{what}: exit {process.returncode}, expected {sorted(allowed)}: {err[-2000:]}")
        elif (process.returncode == 0) != written:
            failures.append(f"{what}: exit {process.returncode} with{'' if written else 'out'} the JSON")
        elif named is not None and named not in err:
            failures.append(f"{what}: the message does not name {named}: {err[-500:]}")

for f in failures:
    print("FAIL:", f)
print(f"{len(CASES)} runs of --solver petsc under memcheck: {len(failures)} failure(s)")
sys.exit(1 if failures else 0)
