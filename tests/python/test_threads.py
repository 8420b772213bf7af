"""The GIL is released while qrl computes, and Ctrl-C stops a long computation cleanly."""
import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np

import qrl


def test_solve_releases_the_gil():
    # N = 6: 864 particles, CHOLMOD, tens of milliseconds. While it runs in a thread, the main
    # thread counts loop turns. A solve holding the GIL would allow none until it ends (a thread
    # holding the GIL in C++ is never asked to drop it); released, the loop turns freely.
    network = qrl.quasi_random_network(cells=6, seed=2)
    done = {}

    def solve():
        start = time.perf_counter()
        done["result"] = qrl.static_stiffness(network, solver="cholmod")
        done["seconds"] = time.perf_counter() - start

    worker = threading.Thread(target=solve)
    turns = 0
    worker.start()
    while worker.is_alive():
        turns += 1
    worker.join()
    assert done["result"].complete
    # A Python loop turn costs < 1 µs; over the solve's >= 5 ms, thousands of turns if released.
    assert done["seconds"] > 0.005 and turns > 1000, (done["seconds"], turns)


def test_two_threads_give_the_serial_answer():
    networks = [qrl.quasi_random_network(cells=4, seed=s) for s in (1, 2)]
    serial = [qrl.static_stiffness(n).C for n in networks]
    results = [None, None]

    def solve(k):
        results[k] = qrl.static_stiffness(networks[k]).C

    threads = [threading.Thread(target=solve, args=(k,)) for k in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert all(np.array_equal(results[k], serial[k]) for k in range(2))


# A child process that starts a computation which would run for minutes, is sent SIGINT after
# 0.5 s, and reports how it ended. A child, because pytest itself stops on a KeyboardInterrupt
# that escapes a test.
CHILD = r"""
import os, signal, sys, threading, time
import qrl
kind = sys.argv[1]
net = qrl.quasi_random_network(cells=4, seed=1)
calls = {
    # max_steps 1e9 and a tolerance no relaxation meets: runs until stopped.
    "dynamic": lambda: qrl.dynamic_stiffness(net, tolerance=1e-300, max_steps=10**9),
    # 10000 realizations of N = 6 on two workers: many minutes of work.
    "ensemble": lambda: qrl.ensemble(cells=6, realizations=10000, threads=2),
    # Least squares on N = 8 (6000 unknowns, CGNR), all six strains: about 15 s.
    "nonlinear": lambda: qrl.nonlinear_stiffness(qrl.quasi_random_network(cells=8, seed=1),
                                                 load_cases="all", formulation="least_squares"),
    # N = 50 with angle springs: ~5 s of generation, which did not poll (issue 25).
    "generate": lambda: qrl.quasi_random_network(cells=50, cphi0=1.0),
}
threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
start = time.perf_counter()
try:
    calls[kind]()
    print("finished", time.perf_counter() - start)
except KeyboardInterrupt:
    print("interrupted", time.perf_counter() - start)
"""


def run_child(kind):
    env = dict(os.environ)
    out = subprocess.run([sys.executable, "-c", CHILD, kind], env=env, capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    word, seconds = out.stdout.split()
    return word, float(seconds)


def test_ctrl_c_stops_a_dynamic_relaxation():
    word, seconds = run_child("dynamic")
    # Signal at 0.5 s; polled every 50 ms and at every step (a step at N = 4 is ~0.1 ms).
    assert word == "interrupted" and seconds < 5, (word, seconds)


def test_ctrl_c_stops_the_generator():
    word, seconds = run_child("generate")
    # Signal at 0.5 s; every generator pass polls every 4096 particles (milliseconds); measured
    # 0.59 s, and 5.3 s (interrupted only when the generator returned) before it polled.
    assert word == "interrupted" and seconds < 2.5, (word, seconds)


def test_ctrl_c_stops_an_ensemble_on_every_worker():
    word, seconds = run_child("ensemble")
    # Each realization (N = 6) takes ~0.1 s: both workers stop within one CG iteration.
    assert word == "interrupted" and seconds < 5, (word, seconds)


def test_ctrl_c_stops_a_minimisation():
    word, seconds = run_child("nonlinear")
    assert word == "interrupted" and seconds < 5, (word, seconds)
