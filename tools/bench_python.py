#!/usr/bin/env python3
"""The cost of calling qrl from Python: qrl.static_stiffness(network) timed in Python against the
same library call timed in C++ (qrl._qrl._library_call_seconds: no argument or result conversion),
on the same network, interleaved in one process so that both see the same machine state.

    PYTHONPATH=build/python python3 tools/bench_python.py --cells 20 --repeats 3

Prints each pair, the best of each, and the overhead (Python / C++ - 1). Not a test: it measures.
"""
import argparse
import time

import qrl
from qrl import _qrl


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--cells", type=int, default=20, help="FCC cells per side N (default 20)")
    parser.add_argument("--repeats", type=int, default=3, help="pairs of calls (default 3)")
    parser.add_argument("--solver", default="auto", help="auto, cholmod or cg (default auto)")
    args = parser.parse_args()
    if args.cells < 2 or args.repeats < 1:
        parser.error("--cells must be >= 2 and --repeats >= 1")

    start = time.perf_counter()
    network = qrl.quasi_random_network(cells=args.cells, kdev=0.67, seed=1)
    print("network: %s (generated in %.2f s)" % (network, time.perf_counter() - start))
    python_times, library_times = [], []
    for r in range(args.repeats):
        library_times.append(_qrl._library_call_seconds(network, solver=args.solver))
        start = time.perf_counter()
        result = qrl.static_stiffness(network, solver=args.solver)
        python_times.append(time.perf_counter() - start)
        print("pair %d: C++ library call %.4f s, Python call %.4f s (solver %s, error estimate %.1e)"
              % (r + 1, library_times[-1], python_times[-1], result.diagnostics.solver,
                 result.diagnostics.error_estimate))
    best_python, best_library = min(python_times), min(library_times)
    print("best of %d: C++ %.4f s, Python %.4f s, overhead %+.2f %%"
          % (args.repeats, best_library, best_python, 100 * (best_python / best_library - 1)))


if __name__ == "__main__":
    main()
