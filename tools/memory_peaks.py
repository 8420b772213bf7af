#!/usr/bin/env python3
"""Fresh peak resident memory of qrl-stiffness runs, the data the memory estimate is fitted to and
tested against (data/memory_peaks.csv; tests/stiffness/memory_estimate_test.cpp).

  python3 tools/memory_peaks.py BUILD_DIR [--only TEXT] > data/memory_peaks.csv

Each case runs `BUILD_DIR/qrl-stiffness -q ...` in its own process, one after the other (a
concurrent run would share the machine's memory bandwidth but not its peaks); the peak is the
child's ru_maxrss (os.wait4). The lattice options are written out in the CSV so that the test can
rebuild each case's estimate from them. ~5 minutes on the project's 2-core machine.
"""
import argparse
import os
import subprocess
import sys
import time

# (cells, method, solver, cphi0, lmin, acut, realizations, threads): the default lattice
# (k_dev 0.67, a_cut 1.9, seed 1) unless said. CHOLMOD up to N = 14, CG up to N = 80, angle
# springs (the default L_min and every triangle), a wide cutoff, a negative c_phi0 (automatic:
# CHOLMOD to prove stability), two realizations on two threads, the dynamic and nonlinear
# cross-checks, and "fracture": qrl-fracture (one thread, realization 0).
CASES = (
    [(n, "static", "cholmod", 0, None, 1.9, 1, 1) for n in (4, 5, 6, 8, 10, 12, 14)]
    + [(n, "static", "cg", 0, None, 1.9, 1, 1) for n in (4, 5, 6, 8, 10, 12, 16, 20, 24, 30, 40, 50, 60, 80)]
    + [(n, "static", "cholmod", 1, 0, 1.9, 1, 1) for n in (4, 6)]
    + [(n, "static", "cholmod", 1, None, 1.9, 1, 1) for n in (4, 6, 8, 10)]
    + [(n, "static", "cg", 1, None, 1.9, 1, 1) for n in (8, 20)]
    + [(20, "static", "cg", 1, 0, 1.9, 1, 1), (6, "static", "cg", 0, None, 3.0, 1, 1)]
    + [(n, "static", "auto", -0.11, None, 1.9, 1, 1) for n in (8, 16)]
    + [(8, "static", "cholmod", 0, None, 1.9, 2, 2), (20, "static", "cg", 0, None, 1.9, 2, 2)]
    + [(n, "dynamic", "auto", 0, None, 1.9, 1, 1) for n in (4, 8, 12)]
    + [(n, "nonlinear", "auto", 0, None, 1.9, 1, 1) for n in (3, 4, 6, 8)]
    + [(n, "fracture", "cholmod", 0, None, 1.9, 1, 1) for n in (4, 6, 8, 10, 12, 14)]
    + [(6, "fracture", "cholmod", 0.5, None, 1.9, 1, 1)]
)
# qrl-fracture runs to failure at N <= 6 (refreshes and rattlers included) and for its first 20 breaks
# above (its memory is that of the set-up and the first refresh; later events allocate nothing new).
FRACTURE_BREAKS_FROM_CELLS = 8

HEADER = "cells,method,solver,cphi0,lmin,acut,realizations,threads,peak_kb,seconds"


def command(build, case):
    cells, method, solver, cphi0, lmin, acut, realizations, threads = case
    if method == "fracture":
        cmd = [os.path.join(build, "qrl-fracture"), "-q", "--cells", str(cells), "--acut", str(acut)]
        if cells >= FRACTURE_BREAKS_FROM_CELLS:
            cmd += ["--max-breaks", "20"]
    else:
        cmd = [os.path.join(build, "qrl-stiffness"), "-q", "--cells", str(cells), "--method", method,
               "--realizations", str(realizations), "--threads", str(threads), "--acut", str(acut)]
    if method == "static":
        cmd += ["--solver", solver]
    if cphi0 != 0:
        cmd += ["--cphi0", str(cphi0)]
    if lmin is not None:
        cmd += ["--lmin", str(lmin)]
    return cmd


def peak(cmd):
    """(peak resident KB, seconds) of one run; exits on a failed run."""
    start = time.monotonic()
    child = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(child.pid, 0)
    seconds = time.monotonic() - start
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit(f"{' '.join(cmd)} failed: {child.stderr.read().decode(errors='replace')}")
    return usage.ru_maxrss, seconds


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("build", help="the build directory with qrl-stiffness")
    parser.add_argument("--only", default="", help="run only the cases whose command line contains TEXT")
    args = parser.parse_args()
    print(HEADER)
    for case in CASES:
        cmd = command(args.build, case)
        if args.only not in " ".join(cmd):
            continue
        kb, seconds = peak(cmd)
        cells, method, solver, cphi0, lmin, acut, realizations, threads = case
        lmin_text = "" if lmin is None else f"{lmin:g}"
        print(f"{cells},{method},{solver},{cphi0:g},{lmin_text},{acut:g},{realizations},{threads},{kb},{seconds:.2f}",
              flush=True)


if __name__ == "__main__":
    main()
