#!/usr/bin/env python3
"""The strength studies of data/strength/ (issue 26), run with the built qrl-strength and summarised.

    python3 tools/strength_studies.py BUILD_DIR run  STUDY[:R]...  # run the named studies (skip done ones),
                                                                   # R realizations instead of the default
    python3 tools/strength_studies.py BUILD_DIR summary           # size_effect.csv, acut.csv, PNGs

Studies: N{cells}_{fcc|qrl}_{bonds|angles} (20 directions: 13 symmetry + 7 random, uniaxial stress,
eps_c = 1e-3; FCC on 1 realization, QRL k_dev = 0.67 on 5; angles: c_phi0 = 0.5), and
N5_qrl_bonds_acut{a} (a_cut = a, L_min = min(1.7, a)). Every run stops past the peak (qrl-strength's
default --stop-at peak). The commands are argument vectors (no shell), the outputs
data/strength/<study>.{csv,json,png}.
"""
import csv
import json
import math
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.path.join(HERE, "..", "data", "strength")


def study_args(name):
    parts = name.split("_")
    cells = int(parts[0][1:])
    lattice, springs = parts[1], parts[2]
    args = ["--cells", str(cells), "--random-directions", "7"]
    args += ["--kdev", "0"] if lattice == "fcc" else ["--kdev", "0.67"]
    args += ["--realizations", "1" if lattice == "fcc" else "5"]
    if springs == "angles":
        args += ["--cphi0", "0.5"]
    if len(parts) > 3 and parts[3].startswith("acut"):
        a = float(parts[3][4:])
        args += ["--acut", repr(a), "--lmin", repr(min(1.7, a))]
    return args


def run(build, names):
    for given in names:
        name, _, realizations = given.partition(":")
        out = os.path.join(DATA, name)
        if os.path.exists(out + ".json"):
            print(name, "done already")
            continue
        args = study_args(name)
        if realizations:
            args[args.index("--realizations") + 1] = realizations
        cmd = [os.path.join(build, "qrl-strength")] + args + [
            "--csv", out + ".csv", "--json", out + ".json", "--plot", out + ".png", "--quiet"]
        print(" ".join(cmd[1:]), flush=True)
        subprocess.run(cmd, check=True)


def family(label):
    """'100', '110', '111' (the symmetry directions by their nonzero components) or 'random'."""
    if label.startswith("random"):
        return "random"
    return {1: "100", 2: "110", 3: "111"}[label.replace("-", "").count("1")]


def paired(runs, a, b):
    """Per realization, family a's mean strength minus family b's over the specimen's mean; then
    mean and standard error over the realizations (nan with one): the anisotropy free of the
    specimen-to-specimen scatter."""
    d = []
    for r in sorted(set(run["realization"] for run in runs)):
        own = [run for run in runs if run["realization"] == r]
        mean = lambda f: sum(float(x["strength"]) for x in own if f(x)) / sum(1 for x in own if f(x))
        d.append((mean(lambda x: family(x["label"]) == a) - mean(lambda x: family(x["label"]) == b)) /
                 mean(lambda x: True))
    m = sum(d) / len(d)
    se = math.sqrt(sum((x - m) ** 2 for x in d) / (len(d) - 1) / len(d)) if len(d) > 1 else float("nan")
    return m, se


def spread(name):
    with open(os.path.join(DATA, name + ".json")) as f:
        j = json.load(f)
    with open(os.path.join(DATA, name + ".csv")) as f:
        runs = list(csv.DictReader(line for line in f if not line.startswith("#")))
    strengths = [float(r["strength"]) for r in runs]
    mean = sum(strengths) / len(strengths)
    sem = math.sqrt(sum((s - mean) ** 2 for s in strengths) / (len(strengths) - 1) / len(strengths))
    s = j["spread"]
    d110, d111 = paired(runs, "100", "110"), paired(runs, "100", "111")
    return {"study": name, "cells": j["lattice"]["cells"], "acut": j["lattice"]["acut"],
            "realizations": j["realizations"], "strength_mean": mean, "strength_sem": sem,
            "cv_of_means": s["cv_of_means"], "max_over_min_of_means": s["max_over_min_of_means"],
            "cv_per_specimen": s["cv_per_realization"]["mean"],
            "cv_per_specimen_sem": s["cv_per_realization"]["sem"],
            "max_over_min_per_specimen": s["max_over_min_per_realization"]["mean"],
            "max_over_min_per_specimen_sem": s["max_over_min_per_realization"]["sem"],
            "paired_100_110": d110[0], "paired_100_110_sem": d110[1],
            "paired_100_111": d111[0], "paired_100_111_sem": d111[1],
            "wall_s": j["wall_s"]}


def write_table(path, rows):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        for r in rows:
            w.writerow(r)


def plot(path, table, x, xlabel, title):
    # The data go to gnuplot through a file; the script names only that file (no user text).
    dat = path + ".dat"
    with open(dat, "w") as f:
        for r in table:
            f.write("{} {} {} {} {}\n".format(r[x], 100 * r["cv_per_specimen"], 100 * r["cv_per_specimen_sem"],
                                               100 * r["cv_of_means"],
                                               100 * r["cv_per_specimen"] / math.sqrt(r["realizations"])))
    script = "\n".join([
        "set terminal pngcairo size 900,600 font 'sans,11' noenhanced",
        "set output '{}'".format(path),
        "set xlabel '{}'".format(xlabel),
        "set ylabel 'spread of strength over 20 directions, CV %'",
        "set title '{}'".format(title),
        "set grid", "set key top right", "set offsets graph 0.05, graph 0.05, graph 0.1, 0",
        "plot '{0}' using 1:2:3 with yerrorlines lw 2 title 'one specimen (mean +- s.e. over the realizations)', "
        "'{0}' using 1:4 with linespoints lw 2 title 'means over the realizations', "
        "'{0}' using 1:5 with lines dt 2 lw 2 title 'one specimen / sqrt(realizations): scatter alone'".format(dat)])
    subprocess.run(["gnuplot"], input=script, text=True, check=True)
    os.remove(dat)


def summary():
    sizes = [n for n in ("N4_qrl_bonds", "N5_qrl_bonds", "N8_qrl_bonds", "N10_qrl_bonds")
             if os.path.exists(os.path.join(DATA, n + ".json"))]
    if sizes:
        table = [spread(n) for n in sizes]
        write_table(os.path.join(DATA, "size_effect.csv"), table)
        plot(os.path.join(DATA, "size_effect.png"), table, "cells", "N (cells per side; 4 N^3 particles)",
             "QRL k_dev = 0.67, bonds only: strength spread over directions against size")
    acuts = sorted((n for n in os.listdir(DATA) if n.startswith("N5_qrl_bonds_acut") and n.endswith(".json")))
    names = [n[:-5] for n in acuts]
    if os.path.exists(os.path.join(DATA, "N5_qrl_bonds.json")):
        names.append("N5_qrl_bonds")
    if names:
        table = sorted((spread(n) for n in names), key=lambda r: r["acut"])
        write_table(os.path.join(DATA, "acut.csv"), table)
        plot(os.path.join(DATA, "acut.png"), table, "acut", "a_cut / d",
             "QRL N = 5, k_dev = 0.67, bonds only: strength spread over directions against a_cut")
    for n in sizes + names:
        r = spread(n)
        print("{study:24} mean {strength_mean:.5g} +- {strength_sem:.2g}  CV of means {cv_of_means:.4f}  "
              "max/min of means {max_over_min_of_means:.4f}  one specimen: CV {cv_per_specimen:.4f} +- "
              "{cv_per_specimen_sem:.4f}, max/min {max_over_min_per_specimen:.4f} +- "
              "{max_over_min_per_specimen_sem:.4f}  paired 100-110 {paired_100_110:+.4f} +- {paired_100_110_sem:.4f}, "
              "100-111 {paired_100_111:+.4f} +- {paired_100_111_sem:.4f}  ({wall_s:.0f} s)".format(**r))


if __name__ == "__main__":
    if len(sys.argv) < 3 or sys.argv[2] not in ("run", "summary"):
        sys.exit(__doc__)
    if sys.argv[2] == "run":
        run(sys.argv[1], sys.argv[3:])
    else:
        summary()
