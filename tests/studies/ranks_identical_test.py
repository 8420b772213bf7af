#!/usr/bin/env python3
"""Issue 17: a study spread over MPI ranks gives the outputs of the serial run, bit for bit.

  ranks_identical_test.py BUILD_DIR MPIEXEC

Runs qrl-stiffness, qrl-sweep, qrl-calibrate and qrl-strength once serially (no launcher) and with
`MPIEXEC -n P --oversubscribe` for P = 1, 2, 3, and compares every output file: equal after the
wall-clock timings are taken out (they differ from run to run) and with "ranks" equal to P (so a
run that was not spread cannot pass for one). Numbers are compared as the text the tools print
(17 significant digits in JSON), i.e. bit for bit. Then a study that fails (every realization
unstable) must fail on P ranks as serially: the same exit code, the same message, no output file.
Issue 25: ranks started with different commands or inputs are refused (exit 2) before any work,
and a refusal every rank meets is said once, by rank 0.
"""
import json
import os
import subprocess
import sys
import tempfile

BUILD, MPIEXEC = os.path.abspath(sys.argv[1]), sys.argv[2]
RANKS = (1, 2, 3)
# Keys whose values are wall-clock times (JSON), or the rank count (checked on its own).
TIME_KEYS = {"timings_s", "wall_s", "seconds", "wall_seconds", "ranks"}
ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
           OMPI_MCA_rmaps_base_oversubscribe="1")
failures = []


def run(command, ranks, cwd):
    launcher = [] if ranks == 0 else [MPIEXEC, "-n", str(ranks), "--oversubscribe"]
    return subprocess.run(launcher + command, cwd=cwd, env=ENV, capture_output=True, text=True, timeout=600)


def without_times(value):
    if isinstance(value, dict):
        return {k: without_times(v) for k, v in value.items() if k not in TIME_KEYS}
    if isinstance(value, list):
        return [without_times(v) for v in value]
    return value


def ranks_recorded(value):
    """Every value of a "ranks" key, at any depth."""
    if isinstance(value, dict):
        return [v for k, v in value.items() if k == "ranks"] + \
            [r for k, v in value.items() if k != "ranks" for r in ranks_recorded(v)]
    if isinstance(value, list):
        return [r for v in value for r in ranks_recorded(v)]
    return []


def csv_without_times(text):
    lines = text.splitlines()
    if not lines:
        return lines
    header = lines[0].split(",")
    keep = [i for i, name in enumerate(header) if "seconds" not in name and not name.endswith("_s")]
    return [",".join(f for i, f in enumerate(line.split(",")) if i in keep) for line in lines]


def compare(name, serial_dir, dir_, ranks, files):
    for f in files:
        a_path, b_path = os.path.join(serial_dir, f), os.path.join(dir_, f)
        if not os.path.exists(b_path):
            failures.append(f"{name}, {ranks} ranks: {f} was not written")
            continue
        a, b = open(a_path).read(), open(b_path).read()
        if f.endswith(".json"):
            ja, jb = json.loads(a), json.loads(b)
            if ranks_recorded(jb) != [ranks] or ranks_recorded(ja) != [1]:
                failures.append(f"{name}, {ranks} ranks: {f} records ranks {ranks_recorded(jb)} "
                                f"(serial: {ranks_recorded(ja)})")
            same = without_times(ja) == without_times(jb)
        else:
            same = csv_without_times(a) == csv_without_times(b)
        if not same:
            failures.append(f"{name}, {ranks} ranks: {f} differs from the serial run's")


CASES = [
    ("qrl-stiffness", ["--cells", "5", "--realizations", "5", "--json", "out.json"], ["out.json"]),
    ("qrl-stiffness", ["--cells", "4", "--realizations", "3", "--cphi0", "0.5", "--lmin", "1.2",
                       "--solver", "cholmod", "--json", "out.json"], ["out.json"]),
    ("qrl-sweep", ["--param", "kdev", "--values", "0.3,0.6", "--cells", "4", "--realizations", "3",
                   "--csv", "sweep.csv", "--realizations-csv", "each.csv"], ["sweep.csv", "each.csv"]),
    ("qrl-calibrate", ["--nu", "0.3", "--cells", "4", "--realizations", "3", "--nu-tol", "0.01", "-q",
                       "--json", "out.json"], ["out.json"]),
    ("qrl-strength", ["--cells", "3", "--realizations", "2", "--random-directions", "1", "-q",
                      "--csv", "runs.csv", "--json", "out.json"], ["runs.csv", "out.json"]),
]

with tempfile.TemporaryDirectory() as top:
    for n, (tool, args, files) in enumerate(CASES):
        name = f"{tool} (case {n})"
        serial = os.path.join(top, f"{n}-serial")
        os.mkdir(serial)
        r = run([os.path.join(BUILD, tool)] + args, 0, serial)
        if r.returncode != 0:
            failures.append(f"{name}: serial run failed ({r.returncode}): {r.stderr[-500:]}")
            continue
        for ranks in RANKS:
            d = os.path.join(top, f"{n}-{ranks}")
            os.mkdir(d)
            r = run([os.path.join(BUILD, tool)] + args, ranks, d)
            if r.returncode != 0:
                failures.append(f"{name}, {ranks} ranks: exit {r.returncode}: {r.stderr[-500:]}")
                continue
            compare(name, serial, d, ranks, files)

    # A study that fails: the cutoff 0.3 d, below the nearest neighbours even at k_dev 0.9, leaves
    # the particles without springs (floppy): exit 3, on every rank, with the serial run's message.
    failing = [os.path.join(BUILD, "qrl-stiffness"), "--cells", "3", "--realizations", "4",
               "--kdev", "0.9", "--acut", "0.3", "--json", "out.json"]
    serial = os.path.join(top, "fail-serial")
    os.mkdir(serial)
    s = run(failing, 0, serial)
    if s.returncode == 0:
        failures.append(f"failing study: the serial run succeeded: {s.stdout[-300:]}")
    for ranks in RANKS:
        d = os.path.join(top, f"fail-{ranks}")
        os.mkdir(d)
        r = run(failing, ranks, d)
        message = [l for l in r.stderr.splitlines() if l.startswith("qrl-stiffness: ") and "realization" in l]
        expected = [l for l in s.stderr.splitlines() if l.startswith("qrl-stiffness: ") and "realization" in l]
        if r.returncode != s.returncode:
            failures.append(f"failing study, {ranks} ranks: exit {r.returncode}, serial {s.returncode}")
        if message[-1:] != expected[-1:]:
            failures.append(f"failing study, {ranks} ranks: message {message[-1:]} instead of {expected[-1:]}")
        if os.path.exists(os.path.join(d, "out.json")):
            failures.append(f"failing study, {ranks} ranks: an output file was written")

    # Issue 25: the ranks must run the same command on the same input. Two commands in one run
    # (MPMD, `A : B`) differing in --cells or --realizations, or in an input file's contents, are
    # refused with exit 2 before any work, said once (by rank 0), no output file written. And any
    # refusal that every rank meets (a bad option) is said once, not once per rank.
    stiffness = os.path.join(BUILD, "qrl-stiffness")
    base = ["--cells", "3", "--realizations", "2", "--json", "out.json"]
    d = os.path.join(top, "agree")
    os.mkdir(d)
    # The same --network path, in two folders, holding two different lattices (seeds 1 and 2).
    for seed in ("1", "2"):
        os.mkdir(os.path.join(d, seed))
        made = run([stiffness, "--cells", "3", "--seed", seed, "--write-network", "net.qrl", "-q"], 0,
                   os.path.join(d, seed))
        if made.returncode != 0:
            failures.append(f"writing a network: exit {made.returncode}: {made.stderr[-300:]}")
    mismatches = {
        "--cells": (d, base, d, ["--cells", "4"] + base[2:]),
        "--realizations": (d, base, d, base[:2] + ["--realizations", "3"] + base[4:]),
        "--network's contents": (os.path.join(d, "1"), ["--network", "net.qrl", "--json", "out.json"],
                                 os.path.join(d, "2"), ["--network", "net.qrl", "--json", "out.json"]),
    }
    for what, (first_dir, first, second_dir, second) in mismatches.items():
        r = subprocess.run([MPIEXEC, "-n", "1", "--oversubscribe", "-wdir", first_dir, stiffness] + first +
                           [":", "-n", "1", "--oversubscribe", "-wdir", second_dir, stiffness] + second,
                           cwd=d, env=ENV, capture_output=True, text=True, timeout=120)
        said = [l for l in r.stderr.splitlines() if "every rank must run the same command" in l]
        if r.returncode != 2 or len(said) != 1:
            failures.append(f"ranks with different {what}: exit {r.returncode} (expected 2), the refusal "
                            f"said {len(said)} time(s) (expected once): {r.stderr[-500:]}")
        if any(os.path.exists(os.path.join(folder, "out.json")) for folder in (first_dir, second_dir)):
            failures.append(f"ranks with different {what}: an output file was written")
    # An output file is no input: one left by an earlier run where rank 0 writes (a folder of its
    # own here, as on ranks without a shared file system) does not set the ranks apart.
    with open(os.path.join(d, "1", "out.json"), "w") as old:
        old.write("{}")
    r = subprocess.run([MPIEXEC, "-n", "1", "--oversubscribe", "-wdir", os.path.join(d, "1"), stiffness] + base +
                       [":", "-n", "1", "--oversubscribe", "-wdir", os.path.join(d, "2"), stiffness] + base,
                       cwd=d, env=ENV, capture_output=True, text=True, timeout=120)
    if r.returncode != 0:
        failures.append(f"ranks differing only in an earlier output file: exit {r.returncode} (expected 0): "
                        f"{r.stderr[-500:]}")
    refused = run([stiffness, "--cells", "2", "--json", "out.json"], 3, d)  # box below 2 a_cut
    said = [l for l in refused.stderr.splitlines() if l.startswith("qrl-stiffness: ")]
    if refused.returncode != 2 or len(said) != 1 or "cells = 2" not in said[0] or "MPI_ABORT" in refused.stderr:
        failures.append(f"--cells 2 on 3 ranks: exit {refused.returncode} (expected 2), said {len(said)} "
                        f"time(s) (expected once, naming cells, no MPI_Abort): {refused.stderr[-500:]}")

for f in failures:
    print("FAIL:", f)
print(f"{len(CASES)} studies on {RANKS} ranks, and a failing one: {len(failures)} failure(s)")
sys.exit(1 if failures else 0)
