#!/usr/bin/env python3
"""Independent check of a qrl-network v1 file against the quasi-random lattice rules.

Recomputes by brute force, from the particle positions alone, what SPEC.md section 3 says the
springs must be, and compares that with the file as sets:
  bonds   every pair with minimum-image distance r < a_cut; rest length r, stiffness c_L*d/r.
  angles  every triangle whose three sides lie in (L_min, a_cut), the arms being the minimum-image
          vectors from the vertex and the third side |r_ik - r_ij|; one spring at each corner,
          theta0 the angle there, stiffness c_phi0*(min(arm)/d)^2.
With --cells and --kdev it also checks the random displacements of section 2: every particle is
the displaced copy of a distinct FCC site a*(n, m, k), n+m+k even, a = d/sqrt(2), with
u = position - site inside the k_dev-scaled rhombic dodecahedron, outside its inscribed sphere
and outside the cube of half side k_dev*a/2, so 0.5*k_dev*d < |u| <= k_dev*d/sqrt(2).

Python 3 standard library only; O(N^2) over particles (fine up to a few thousand).
Exit status: 0 everything matches, 1 differences found, 2 unreadable input or bad options.

  tools/check_network.py out.txt --cells 3 --kdev 0.67
  tools/check_network.py --self-test
  tools/check_network.py --write-fcc data/networks/fcc-3cells.txt --cells 3
"""

import argparse
import math
import os
import sys
import tempfile

# Relative tolerance on rest lengths, angles and stiffnesses, and the absolute slack (in units
# of d) on the displacement conditions and on distances at a cutoff.
VALUE_TOLERANCE = 1e-9
GEOMETRY_SLACK = 1e-9
MAX_LISTED = 20


class FormatError(Exception):
    pass


# ----------------------------------------------------------------------------------------------
# Reading and writing


def read_network(path):
    """Returns dict(box, positions, bonds, angles); raises FormatError "<path>:<line>: ..."."""
    with open(path, encoding="ascii", errors="replace") as handle:
        records = []
        for number, line in enumerate(handle, start=1):
            words = line.split()
            if words and not words[0].startswith("#"):
                records.append((number, words))
    position = 0  # records consumed so far

    def fail(message):
        number = records[max(position, 1) - 1][0] if records else 1
        raise FormatError("%s:%d: %s" % (path, number, message))

    def next_record(what):
        nonlocal position
        if position >= len(records):
            fail("expected %s, got the end of the file" % what)
        position += 1
        return records[position - 1][1]

    def numbers(words, count, what, kinds):
        if len(words) != count:
            fail("expected %d fields for %s, got %d" % (count, what, len(words)))
        values = []
        for word, kind in zip(words, kinds):
            try:
                value = int(word) if kind == "i" else float(word)
            except ValueError:
                fail("expected %s in %s, got '%s'" % (
                    "an integer" if kind == "i" else "a number", what, word))
            if kind == "f" and not math.isfinite(value):
                fail("expected a finite number in %s, got '%s'" % (what, word))
            values.append(value)
        return values

    def section(keyword):
        words = next_record("'%s <count>'" % keyword)
        if words[0] != keyword or len(words) != 2:
            fail("expected '%s <count>', got '%s'" % (keyword, " ".join(words)))
        (count,) = numbers(words[1:], 1, keyword + " count", "i")
        if count < 0:
            fail("expected a count >= 0, got %d" % count)
        return count

    words = next_record("'box Lx Ly Lz'")
    if words[0] != "box":
        fail("expected 'box Lx Ly Lz', got '%s'" % words[0])
    box = numbers(words[1:], 3, "box", "fff")
    positions = [numbers(next_record("particle %d" % p), 3, "particle %d" % p, "fff")
                 for p in range(section("particles"))]
    particles = len(positions)
    bonds = []
    for b in range(section("bonds")):
        i, j, r0, k = numbers(next_record("bond %d" % b), 4, "bond %d" % b, "iiff")
        if not (0 <= i < particles and 0 <= j < particles):
            fail("expected indices in [0, %d) in bond %d" % (particles, b))
        bonds.append((i, j, r0, k))
    angles = []
    for a in range(section("angles")):
        i, j, k, theta0, kphi = numbers(next_record("angle %d" % a), 5, "angle %d" % a, "iiiff")
        if not all(0 <= index < particles for index in (i, j, k)):
            fail("expected indices in [0, %d) in angle %d" % (particles, a))
        angles.append((i, j, k, theta0, kphi))
    if position < len(records):
        position += 1
        fail("expected the end of the file after the angles")
    return {"box": box, "positions": positions, "bonds": bonds, "angles": angles}


def write_network(path, network):
    with open(path, "w", encoding="ascii") as out:
        out.write("# qrl-network v1\n")
        for line in network.get("comments", []):
            out.write("# %s\n" % line)
        out.write("box %.17g %.17g %.17g\n" % tuple(network["box"]))
        out.write("particles %d\n" % len(network["positions"]))
        for x in network["positions"]:
            out.write("%.17g %.17g %.17g\n" % tuple(x))
        out.write("bonds %d\n" % len(network["bonds"]))
        for bond in network["bonds"]:
            out.write("%d %d %.17g %.17g\n" % bond)
        out.write("angles %d\n" % len(network["angles"]))
        for angle in network["angles"]:
            out.write("%d %d %d %.17g %.17g\n" % angle)


# ----------------------------------------------------------------------------------------------
# Geometry


def minimum_image(delta, box):
    return [c - side * round(c / side) for c, side in zip(delta, box)]


def separation(positions, box, i, j):
    return minimum_image([b - a for a, b in zip(positions[i], positions[j])], box)


def norm(v):
    return math.sqrt(sum(c * c for c in v))


def angle_between(u, v):
    cross = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
    return math.atan2(norm(cross), sum(a * b for a, b in zip(u, v)))


def nearest_fcc_site(x, a):
    """Nearest point a*(n, m, k) with n+m+k even (the D3 lattice, Conway & Sloane)."""
    y = [c / a for c in x]
    site = [round(c) for c in y]
    if sum(site) % 2:
        worst = max(range(3), key=lambda c: abs(y[c] - site[c]))
        site[worst] += 1 if y[worst] > site[worst] else -1
    return site


# ----------------------------------------------------------------------------------------------
# What the springs must be


def expected_bonds(network, o):
    """{(i, j): (r0, k)} for i < j, and the pairs within the slack of the cutoff."""
    positions, box = network["positions"], network["box"]
    cutoff = o.acut * o.d
    bonds, borderline = {}, set()
    for i in range(len(positions)):
        for j in range(i + 1, len(positions)):
            r = norm(separation(positions, box, i, j))
            if abs(r - cutoff) <= GEOMETRY_SLACK * o.d:
                borderline.add((i, j))
            elif r < cutoff:
                bonds[(i, j)] = (r, o.cL * o.d / r)
    return bonds, borderline


def expected_angles(network, o):
    """{(vertex, arm, arm) with arms ascending: (theta0, kphi)}, and the borderline triples."""
    angles, borderline = {}, set()
    if o.cphi0 == 0.0 or o.lmin >= o.acut:
        return angles, borderline
    positions, box = network["positions"], network["box"]
    low, high = o.lmin * o.d, o.acut * o.d

    def side_class(r):
        if abs(r - low) <= GEOMETRY_SLACK * o.d or abs(r - high) <= GEOMETRY_SLACK * o.d:
            return "borderline"
        return "in" if low < r < high else "out"

    for i in range(len(positions)):
        shell = []  # (j, arm vector, its length, borderline?)
        for j in range(len(positions)):
            if j == i:
                continue
            arm = separation(positions, box, i, j)
            length = norm(arm)
            kind = side_class(length)
            if kind != "out":
                shell.append((j, arm, length, kind == "borderline"))
        for s, (j, arm_j, length_j, border_j) in enumerate(shell):
            for k, arm_k, length_k, border_k in shell[s + 1:]:
                third = side_class(norm([b - a for a, b in zip(arm_j, arm_k)]))
                key = (i, min(j, k), max(j, k))
                if third == "out":
                    continue
                if border_j or border_k or third == "borderline":
                    borderline.add(key)
                    continue
                kphi = o.cphi0 * o.cL * o.d ** 2 * (min(length_j, length_k) / o.d) ** 2
                angles[key] = (angle_between(arm_j, arm_k), kphi)
    return angles, borderline


# ----------------------------------------------------------------------------------------------
# Comparison


def close(a, b):
    return a == b or abs(a - b) <= VALUE_TOLERANCE * max(abs(a), abs(b))


def compare_springs(kind, names, expected, borderline, found, problems):
    """found: list of (key, values) in file order. Appends problem lines; returns match count."""
    seen = set()
    matched = 0
    for number, (key, values) in enumerate(found):
        if key in seen:
            problems.append("%s %d %s: listed twice" % (kind, number, key))
            continue
        seen.add(key)
        if key in borderline:
            matched += 1
            continue
        if key not in expected:
            problems.append("%s %d %s: not expected by the rules" % (kind, number, key))
            continue
        for name, want, got in zip(names, expected[key], values):
            if not close(want, got):
                problems.append("%s %d %s: %s = %.17g, expected %.17g" % (
                    kind, number, key, name, got, want))
                break
        else:
            matched += 1
    for key in sorted(set(expected) - seen):
        problems.append("%s %s missing: expected %s" % (kind, key, ", ".join(
            "%s = %.17g" % (name, value) for name, value in zip(names, expected[key]))))
    return matched


def check_displacements(network, o, problems):
    positions, box = network["positions"], network["box"]
    a = o.d / math.sqrt(2.0)
    period = 2 * o.cells
    side = o.cells * math.sqrt(2.0) * o.d
    if not all(close(length, side) for length in box):
        problems.append("box %s, expected %.17g per side for %d cells" % (box, side, o.cells))
        return
    if len(positions) != 4 * o.cells ** 3:
        problems.append("%d particles, expected 4*cells^3 = %d" % (len(positions), 4 * o.cells ** 3))
    k, slack = o.kdev, GEOMETRY_SLACK * o.d
    owners = {}
    for p, x in enumerate(positions):
        site = nearest_fcc_site(x, a)
        u = minimum_image([c - a * n for c, n in zip(x, site)], box)
        key = tuple(n % period for n in site)
        if key in owners:
            problems.append("particles %d and %d are both nearest to FCC site %s" % (
                owners[key], p, key))
        owners[key] = p
        length = norm(u)
        faces = max((abs(u[c1]) + abs(u[c2])) / math.sqrt(2.0)
                    for c1, c2 in ((0, 1), (0, 2), (1, 2)))
        failed = []
        if not (0.5 * k * o.d - slack <= length <= k * o.d / math.sqrt(2.0) + slack):
            failed.append("|u| = %.6g d not in (%.6g, %.6g] d" % (
                length / o.d, 0.5 * k, k / math.sqrt(2.0)))
        if faces > 0.5 * k * o.d + slack:
            failed.append("outside the dodecahedron (max |u.n_p| = %.6g d > %.6g d)" % (
                faces / o.d, 0.5 * k))
        if max(abs(c) for c in u) < 0.5 * k * a - slack:
            failed.append("inside the cube (max |u_c| = %.6g d < %.6g d)" % (
                max(abs(c) for c in u) / o.d, 0.5 * k * a / o.d))
        if failed:
            problems.append("particle %d: displacement %s from site %s: %s" % (
                p, ["%.6g" % c for c in u], key, "; ".join(failed)))


def check(network, o):
    """Returns (problem lines, summary line)."""
    problems = []
    smallest = min(network["box"])
    if smallest < 2.0 * o.acut * o.d:
        problems.append("smallest box side %.17g < 2*a_cut = %.17g: the minimum image is not "
                        "unique" % (smallest, 2.0 * o.acut * o.d))
        return problems, "box too small"
    bonds, bond_borderline = expected_bonds(network, o)
    found_bonds = [((min(i, j), max(i, j)), (r0, k)) for i, j, r0, k in network["bonds"]]
    bonds_ok = compare_springs("bond", ("r0", "k"), bonds, bond_borderline, found_bonds, problems)
    angles, angle_borderline = expected_angles(network, o)
    found_angles = [((i, min(j, k), max(j, k)), (theta0, kphi))
                    for i, j, k, theta0, kphi in network["angles"]]
    angles_ok = compare_springs("angle", ("theta0", "kphi"), angles, angle_borderline,
                                found_angles, problems)
    displaced = o.cells is not None and o.kdev is not None
    if displaced:
        check_displacements(network, o, problems)
    summary = "%d particles; %d bonds and %d angle springs match the rules" % (
        len(network["positions"]), bonds_ok, angles_ok)
    if displaced:
        summary += "; displacements as SPEC section 2 requires for k_dev = %g" % o.kdev
    borderline = len(bond_borderline) + len(angle_borderline)
    if borderline:
        summary += " (%d springs within %g d of a cutoff, accepted either way)" % (
            borderline, GEOMETRY_SLACK)
    return problems, summary


# ----------------------------------------------------------------------------------------------
# Known-answer lattices for --write-fcc and --self-test


def fcc_network(o, shift=(0.0, 0.0, 0.0)):
    """The FCC of o.cells cells, every site moved by `shift`, with springs found from lattice
    offsets (not from a distance search): the known answer the checker must reproduce."""
    a = o.d / math.sqrt(2.0)
    period = 2 * o.cells
    side = period * a
    sites = [(n, m, k) for n in range(period) for m in range(period) for k in range(period)
             if (n + m + k) % 2 == 0]
    index = {site: s for s, site in enumerate(sites)}
    positions = [[(a * n + shift[c]) % side for c, n in enumerate(site)] for site in sites]
    box = [side] * 3
    reach = int(o.acut * math.sqrt(2.0)) + 1
    offsets = [(x, y, z) for x in range(-reach, reach + 1) for y in range(-reach, reach + 1)
               for z in range(-reach, reach + 1)
               if (x + y + z) % 2 == 0 and 0 < math.sqrt(x * x + y * y + z * z) * a < o.acut * o.d]

    def neighbour(site, offset):
        return index[tuple((n + dn) % period for n, dn in zip(site, offset))]

    bonds = set()
    for site in sites:
        for offset in offsets:
            bonds.add(tuple(sorted((index[site], neighbour(site, offset)))))
    bond_list = []
    for i, j in sorted(bonds):
        r = norm(separation(positions, box, i, j))
        bond_list.append((i, j, r, o.cL * o.d / r))
    angle_list = []
    if o.cphi0 != 0.0 and o.lmin < o.acut:
        shell = [p for p in offsets if math.sqrt(sum(c * c for c in p)) * a > o.lmin * o.d]
        for site in sites:
            i = index[site]
            for s, p in enumerate(shell):
                for q in shell[s + 1:]:
                    third = math.sqrt(sum((b - c) ** 2 for b, c in zip(p, q))) * a
                    if o.lmin * o.d < third < o.acut * o.d:
                        j, k = neighbour(site, p), neighbour(site, q)
                        arm_j = separation(positions, box, i, j)
                        arm_k = separation(positions, box, i, k)
                        kphi = o.cphi0 * o.cL * min(norm(arm_j), norm(arm_k)) ** 2
                        angle_list.append((i, j, k, angle_between(arm_j, arm_k), kphi))
    return {"box": box, "positions": positions, "bonds": bond_list, "angles": angle_list,
            "comments": ["perfect FCC, %d cells, d = %r, a_cut = %r d, c_L = %r, "
                         "c_phi0 = %r c_L d^2, L_min = %r d" % (
                             o.cells, o.d, o.acut, o.cL, o.cphi0, o.lmin),
                         "written by tools/check_network.py --write-fcc, independently of qrl"]}


def self_test():
    """Known answers: the checker must accept exact lattices and refuse each kind of error."""
    def options(**changes):
        values = dict(acut=1.9, cL=1.0, d=1.0, cphi0=0.0, lmin=1.7, cells=3, kdev=0.0)
        values.update(changes)
        return argparse.Namespace(**values)

    def outcome(network, o, through_file):
        if through_file:
            with tempfile.TemporaryDirectory() as folder:
                path = os.path.join(folder, "net.txt")
                write_network(path, network)
                network = read_network(path)
        return check(network, o)

    def with_change(network, key, change):
        copy = dict(network)
        copy[key] = change(list(network[key]))
        return copy

    perfect = fcc_network(options())
    angled_options = options(cphi0=-0.11, d=2.0, cL=3.0)
    angled = fcc_network(angled_options)
    kdev = 0.5
    along_x = fcc_network(options(), shift=(0.6 * kdev, 0.0, 0.0))
    diagonal = 0.6 * kdev / math.sqrt(3.0)
    into_cube = fcc_network(options(), shift=(diagonal, diagonal, diagonal))
    too_short = fcc_network(options(), shift=(0.45 * kdev, 0.0, 0.0))
    cases = [
        # (name, network, options, should pass)
        ("perfect FCC, 3 cells", perfect, options(), True),
        ("perfect FCC with angle springs, d = 2, c_L = 3", angled, angled_options, True),
        ("every site moved 0.6 k_dev d towards a hole", along_x, options(kdev=kdev), True),
        ("a bond missing", with_change(perfect, "bonds", lambda b: b[:-1]), options(), False),
        ("a bond listed twice", with_change(perfect, "bonds", lambda b: b + b[:1]), options(),
         False),
        ("a rest length off by 1e-8",
         with_change(perfect, "bonds", lambda b: [(b[0][0], b[0][1], b[0][2] * (1 + 1e-8),
                                                   b[0][3])] + b[1:]), options(), False),
        ("a stiffness off by 1e-8",
         with_change(perfect, "bonds", lambda b: [(b[0][0], b[0][1], b[0][2],
                                                   b[0][3] * (1 + 1e-8))] + b[1:]), options(),
         False),
        ("an angle spring missing", with_change(angled, "angles", lambda a: a[1:]),
         angled_options, False),
        ("an angle spring the rules do not make",
         with_change(angled, "angles", lambda a: a + [(0, 1, 2, 1.0, 1.0)]), angled_options,
         False),
        ("a wrong rest angle",
         with_change(angled, "angles", lambda a: [a[0][:3] + (a[0][3] + 1e-6, a[0][4])] + a[1:]),
         angled_options, False),
        ("angle springs where c_phi0 = 0", angled, options(cphi0=0.0, d=2.0, cL=3.0), False),
        ("a lattice not displaced at all for k_dev = 0.5", perfect, options(kdev=kdev), False),
        ("displacements inside the sphere", too_short, options(kdev=kdev), False),
        ("displacements inside the cube", into_cube, options(kdev=kdev), False),
        ("the wrong number of cells", perfect, options(cells=4), False),
    ]
    failures = 0
    for name, network, o, should_pass in cases:
        for through_file in (False, True):
            problems, _ = outcome(network, o, through_file)
            passed = not problems
            verdict = "ok  " if passed == should_pass else "FAIL"
            failures += passed != should_pass
            print("%s %s%s: %s" % (verdict, name, " (via a file)" if through_file else "",
                                   "accepted" if passed else problems[0]))
    counts = (len(perfect["bonds"]), 108 * 21, len(angled["angles"]))
    print("perfect FCC, 108 particles: %d bonds (21 per particle: %d); %d angle springs" % counts)
    failures += counts[0] != counts[1]
    print("self-test %s" % ("passed" if failures == 0 else "FAILED (%d)" % failures))
    return 0 if failures == 0 else 1


# ----------------------------------------------------------------------------------------------


def main():
    parser = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0],
        epilog="Lengths in units of d; c_phi0 in units of c_L*d^2 (SPEC section 1).")
    parser.add_argument("network", nargs="?", help="qrl-network v1 file to check")
    parser.add_argument("--acut", type=float, default=1.9, help="bond cutoff a_cut / d (1.9)")
    parser.add_argument("--cL", type=float, default=1.0, help="bond stiffness scale c_L (1)")
    parser.add_argument("--d", type=float, default=1.0, help="FCC nearest-neighbour distance (1)")
    parser.add_argument("--cphi0", type=float, default=0.0,
                        help="angular stiffness c_phi0 / (c_L d^2) (0: no angle springs)")
    parser.add_argument("--lmin", type=float, default=1.7, help="angle shell bound L_min / d (1.7)")
    parser.add_argument("--cells", type=int, help="FCC cells per box side N")
    parser.add_argument("--kdev", type=float,
                        help="displacement amplitude k_dev (with --cells: check the displacements)")
    parser.add_argument("--self-test", action="store_true",
                        help="check the checker on lattices with a known answer")
    parser.add_argument("--write-fcc", metavar="PATH",
                        help="write the perfect FCC of --cells cells (default 3) and exit")
    o = parser.parse_args()
    if o.self_test:
        return self_test()
    if o.d <= 0 or o.acut <= 0 or o.cL <= 0 or not 0 <= o.lmin:
        parser.error("need d > 0, a_cut > 0, c_L > 0 and L_min >= 0")
    if o.write_fcc:
        o.cells = 3 if o.cells is None else o.cells
        if o.cells * math.sqrt(2.0) < 2 * o.acut:
            parser.error("the box must be at least 2*a_cut")
        write_network(o.write_fcc, fcc_network(o))
        return 0
    if o.network is None:
        parser.error("give a network file, --self-test or --write-fcc")
    try:
        network = read_network(o.network)
    except (OSError, FormatError) as error:
        print("check_network: %s" % error, file=sys.stderr)
        return 2
    problems, summary = check(network, o)
    if not problems:
        print("ok: %s" % summary)
        return 0
    print("%d differences:" % len(problems))
    for line in problems[:MAX_LISTED]:
        print("  " + line)
    if len(problems) > MAX_LISTED:
        print("  ... and %d more" % (len(problems) - MAX_LISTED))
    return 1


if __name__ == "__main__":
    sys.exit(main())
