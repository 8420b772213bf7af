#!/usr/bin/env python3
"""Cross-check of qrl's static stiffness with LAMMPS, through the --write-lammps export.

For each case (a small quasi-random lattice, with and without angle springs):
  1. qrl-stiffness generates it and writes it twice from the same run: --write-network (qrl-network
     v1) and --write-lammps (LAMMPS data file);
  2. qrl-stiffness --network reads it back and computes C (static, exact);
  3. LAMMPS reads the data file (units lj, bond_style harmonic, angle_style harmonic, no pair
     interactions: pair_style zero), checks with `run 0` that the lattice is stress-free (zero
     energy and pressure), then for each of the six Voigt strains J applies +eps and -eps to the
     box (change_box ... remap: affine), relaxes the particles (min_style cg, tight tolerances)
     and reads the pressure tensor. LAMMPS's pressure is P = -sigma (no kinetic part: no
     velocities), taken in the strained volume, so column J of C is
        C_IJ = -(P_I(+eps) - P_I(-eps)) / (2 eps)
     with engineering shear (a tilt xy = eps*Ly is the shear gamma_12 = eps; Voigt order
     11 22 33 23 13 12 = pxx pyy pzz pyz pxz pxy). The rotation part of a tilt and the difference
     between Cauchy and second Piola-Kirchhoff stress are O(eps * sigma) = O(eps^2) at a stress-free
     state; central differences leave an O(eps^2) relative error.
  4. prints both, and the largest difference relative to max|C| (also for C11, C12, C44, the cubic
     averages of SPEC section 4).

Needs `lmp` (Debian package lammps) and a built qrl-stiffness. Exit status 0 when every case
agrees within --tolerance, 1 otherwise, 2 on a usage or run error.

  tools/lammps_check.py --qrl-stiffness build/qrl-stiffness [--lmp lmp] [--strain 1e-5]
"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile

# (cells, cphi0, lmin, seed): without angles; with positive and with the paper's negative c_phi0.
CASES = [
    (3, 0.0, 1.7, 1),
    (3, 1.0, 1.7, 2),
    (4, 0.0, 1.7, 3),
    (4, 1.0, 1.7, 4),
    (4, -0.11, 1.7, 5),
]

VOIGT = ["xx", "yy", "zz", "yz", "xz", "xy"]


def run(command, cwd):
    result = subprocess.run(command, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if result.returncode != 0:
        sys.stderr.write(" ".join(command) + "\n" + result.stdout)
        raise SystemExit(2)
    return result.stdout


def strain_commands(component, eps):
    """change_box commands for the Voigt strain `component` of size eps (engineering shear)."""
    if component < 3:
        axis = "xyz"[component]
        return ["change_box all %s scale %.17g remap" % (axis, 1.0 + eps)]
    # x += gamma*y (xy, tilt over Ly), x += gamma*z (xz, over Lz), y += gamma*z (yz, over Lz)
    tilt, length = {3: ("yz", "lz"), 4: ("xz", "lz"), 5: ("xy", "ly")}[component]
    return ["variable tilt equal %.17g*%s" % (eps, length),
            "change_box all %s final ${tilt} remap" % tilt]


def lammps_input(data_file, atom_style, states, etol, ftol):
    """One LAMMPS input that evaluates every state (None = the unstrained lattice, run 0)."""
    lines = []
    for index, state in enumerate(states):
        lines += ["clear",
                  "units lj",
                  "atom_style %s" % atom_style,
                  "boundary p p p",
                  "bond_style harmonic"]
        if atom_style == "angle":
            lines.append("angle_style harmonic")
        lines += ["read_data %s" % data_file,
                  # No pair forces: only the springs. A zero pair style gives the neighbour and
                  # ghost cutoff; the ghost cutoff must cover every bond and angle arm.
                  "pair_style zero 2.0",
                  "pair_coeff * *",
                  "special_bonds lj/coul 1 1 1",
                  "comm_modify cutoff 4.5",
                  "change_box all triclinic",
                  # Thermo output makes the pressure computes current at the last step, which the
                  # variables printed after the run read.
                  "thermo_style custom step pe pxx pyy pzz pyz pxz pxy" + ("" if state is None else " fnorm"),
                  "thermo_modify norm no"]
        if state is None:
            lines.append("run 0")
        else:
            component, eps = state
            lines += strain_commands(component, eps)
            lines += ["min_style cg",
                      "min_modify line quadratic",
                      "minimize %g %g 50000 1000000" % (etol, ftol)]
        lines += ["variable e equal pe", "variable fn equal %s" % ("0" if state is None else "fnorm")]
        for name in ["pxx", "pyy", "pzz", "pyz", "pxz", "pxy"]:
            lines += ["variable v%s equal %s" % (name, name), "variable f%s format v%s %%.17g" % (name, name)]
        lines += ["variable fe format e %.17g", "variable ffn format fn %.17g"]
        lines.append("print \"STATE %d ${fe} ${ffn} ${fpxx} ${fpyy} ${fpzz} ${fpyz} ${fpxz} ${fpxy}\"" % index)
    return "\n".join(lines) + "\n"


def parse_states(output, count):
    values = {}
    for line in output.splitlines():
        if line.startswith("STATE "):
            words = line.split()
            values[int(words[1])] = [float(w) for w in words[2:]]
    if len(values) != count:
        sys.stderr.write(output[-3000:])
        raise SystemExit("LAMMPS printed %d of %d states" % (len(values), count))
    return [values[i] for i in range(count)]


def cubic(C):
    c11 = (C[0][0] + C[1][1] + C[2][2]) / 3
    c12 = (C[0][1] + C[0][2] + C[1][2]) / 3
    c44 = (C[3][3] + C[4][4] + C[5][5]) / 3
    return c11, c12, c44


def format_matrix(C):
    return "\n".join("    " + " ".join("%11.6f" % v for v in row) for row in C)


def check_case(args, workdir, cells, cphi0, lmin, seed):
    tag = "N%d_cphi%g" % (cells, cphi0)
    net, data, js = tag + ".net", tag + ".data", tag + ".json"
    run([args.qrl_stiffness, "-q", "--cells", str(cells), "--cphi0", repr(cphi0), "--lmin", repr(lmin),
         "--seed", str(seed), "--realizations", "1", "--write-network", net, "--write-lammps", data], workdir)
    run([args.qrl_stiffness, "-q", "--network", net, "--json", js], workdir)
    with open(os.path.join(workdir, js)) as f:
        result = json.load(f)
    C_qrl = result["realizations"][0]["stiffness"]
    counts = result["counts"]
    with open(os.path.join(workdir, data)) as f:
        header = f.read(2000)
    atom_style = "angle" if "Atoms # angle" in header or " angles\n" in header else "bond"

    states = [None] + [(j, s * args.strain) for j in range(6) for s in (1, -1)]
    script = lammps_input(data, atom_style, states, args.etol, args.ftol)
    with open(os.path.join(workdir, tag + ".in"), "w") as f:
        f.write(script)
    output = run([args.lmp, "-in", tag + ".in", "-log", tag + ".log", "-echo", "none", "-screen", "none"], workdir)
    with open(os.path.join(workdir, tag + ".log")) as f:
        output = f.read()
    values = parse_states(output, len(states))

    energy0, _, *pressure0 = values[0]
    C_lmp = [[0.0] * 6 for _ in range(6)]
    largest_fnorm = 0.0
    for j in range(6):
        plus, minus = values[1 + 2 * j], values[2 + 2 * j]
        largest_fnorm = max(largest_fnorm, plus[1], minus[1])
        for i in range(6):
            C_lmp[i][j] = -(plus[2 + i] - minus[2 + i]) / (2 * args.strain)
    scale = max(abs(v) for row in C_qrl for v in row)
    error = max(abs(C_lmp[i][j] - C_qrl[i][j]) for i in range(6) for j in range(6)) / scale
    cq, cl = cubic(C_qrl), cubic(C_lmp)
    cubic_error = [abs(a - b) / abs(a) for a, b in zip(cq, cl)]

    print("case cells=%d cphi0=%g lmin=%g seed=%d: %d particles, %d bonds, %d angle springs (atom_style %s)"
          % (cells, cphi0, lmin, seed, counts.get("particles"), counts.get("bonds"), counts.get("angles"), atom_style))
    print("  run 0 (unstrained): energy %.3g, max|P| %.3g" % (energy0, max(abs(p) for p in pressure0)))
    print("  largest residual force norm after minimization: %.3g" % largest_fnorm)
    print("  C from qrl-stiffness --network:\n" + format_matrix(C_qrl))
    print("  C from LAMMPS (strain +-%g):\n" % args.strain + format_matrix(C_lmp))
    print("  C11 %.10f vs %.10f, C12 %.10f vs %.10f, C44 %.10f vs %.10f (qrl vs LAMMPS)"
          % (cq[0], cl[0], cq[1], cl[1], cq[2], cl[2]))
    print("  max|C_LAMMPS - C_qrl| / max|C_qrl| = %.3g; relative C11 %.3g, C12 %.3g, C44 %.3g"
          % (error, *cubic_error))
    stress_free = abs(energy0) < 1e-20 * max(1, counts.get("bonds", 1)) and max(abs(p) for p in pressure0) < 1e-12
    ok = error <= args.tolerance and stress_free
    print("  %s\n" % ("agree" if ok else "DISAGREE" if stress_free else "NOT STRESS-FREE"))
    return ok, error


def main():
    sys.stdout.reconfigure(line_buffering=True)
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--qrl-stiffness", default="build/qrl-stiffness", help="path of qrl-stiffness")
    parser.add_argument("--lmp", default="lmp", help="LAMMPS executable (default: lmp)")
    parser.add_argument("--strain", type=float, default=1e-5, help="strain amplitude eps (default 1e-5)")
    parser.add_argument("--etol", type=float, default=0.0, help="LAMMPS minimize etol (default 0)")
    parser.add_argument("--ftol", type=float, default=1e-12, help="LAMMPS minimize ftol (default 1e-12)")
    parser.add_argument("--tolerance", type=float, default=1e-6,
                        help="largest allowed max|dC|/max|C| (default 1e-6)")
    parser.add_argument("--keep", metavar="DIR", help="work in DIR and keep the files")
    args = parser.parse_args()
    args.qrl_stiffness = os.path.abspath(args.qrl_stiffness)
    if not os.access(args.qrl_stiffness, os.X_OK):
        raise SystemExit("qrl-stiffness not found at %s (build it, or pass --qrl-stiffness)" % args.qrl_stiffness)
    if shutil.which(args.lmp) is None:
        raise SystemExit("LAMMPS (%s) not found: on Debian, apt-get install lammps" % args.lmp)

    workdir = args.keep or tempfile.mkdtemp(prefix="qrl-lammps-check-")
    os.makedirs(workdir, exist_ok=True)
    results = [check_case(args, workdir, *case) for case in CASES]
    if not args.keep:
        shutil.rmtree(workdir)
    worst = max(e for _, e in results)
    print("worst max|C_LAMMPS - C_qrl| / max|C_qrl| over %d cases: %.3g (tolerance %g)"
          % (len(results), worst, args.tolerance))
    return 0 if all(ok for ok, _ in results) else 1


if __name__ == "__main__":
    sys.exit(main())
