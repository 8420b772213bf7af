#!/usr/bin/env python3
"""The layers of qrl, read from the tree: checks that no include points upward, and draws them.

  tools/layers.py --check              exit 1, naming file and line, for an include against the order
  tools/layers.py --draw docs/layers   (re)draw the picture of the README's architecture section:
                                       docs/layers.gp (its gnuplot script) and docs/layers.png
  tools/layers.py --check --compare docs/layers.gp   also fail when the picture is not the tree's

The order (one direction of flow, conventions of the README's "How it works"):
  common → geometry → network → export → mechanics → stiffness → io → studies → app
with three layers beside the chain that depend on common only, so that any layer above common may
use them: parallel (the MPI ranks of a run, shared by stiffness, studies and the tools), linalg (the
block Hessian, block CG, preconditioners, CHOLMOD: mechanics assembles into its matrix, stiffness
solves with it) and elasticity (moduli of a C). src/<layer>/ includes "<other layer>/..." only from layers below it; the library layers
never include app/ or the command-line and JSON libraries (CLI11, nlohmann), which only the
application layer (not installed) and the tools use. The Python bindings (python/) use the public
headers only, as any program linking the installed library would. Public headers (include/qrl/) are the API
that every layer above the one implementing them may include; the picture lists them under it.
"""
import argparse
import collections
import os
import re
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

CHAIN = ["common", "geometry", "network", "export", "mechanics", "stiffness", "io", "studies", "app"]
# The layers beside the chain, each with the row of the picture its box is drawn beside.
BESIDE = {"parallel": "geometry", "linalg": "mechanics", "elasticity": "studies"}
LEVEL = {name: i for i, name in enumerate(CHAIN)}
for _side in BESIDE:
    LEVEL[_side] = 0.5  # above common, below everything else; neither uses the other
ROLE = {
    "common": "timings and number text (header only)",
    "geometry": "FCC sites, displacement sampler, random streams",
    "network": "Network as plain data, validation, the network file, spring connection",
    "mechanics": "each spring kind's terms; energy, forces, virial; H, Ξ, B at the reference",
    "linalg": "block Hessian, block CG, preconditioners, CHOLMOD",
    "parallel": "the MPI ranks of a run (trivial without MPI)",
    "stiffness": "static C with its error estimate, also across ranks; dynamic, nonlinear, finite-strain checks",
    "studies": "realizations in parallel, sweeps, calibration and the tools' studies, with their tables",
    "io": "the network file of a run (read and checked), the fracture outputs",
    "export": "exporters of a network: LAMMPS data, extended XYZ, VTK",
    "app": "tools only, not installed: options, main(), output files, memory, JSON, gnuplot",
    "elasticity": "moduli of a C: cubic constants, η, E, ν, bounds, statistics",
}
# The layer that implements each public header (include/qrl/<name>.hpp). A new public header must be
# added here: --check says so.
PUBLIC = {
    "error": "common", "version": "common", "names": "common", "qrl": "studies",
    "lattice_parameters": "geometry", "lattice": "network", "network": "network", "network_io": "network", "ordering": "linalg",
    "stiffness": "stiffness", "cross_checks": "stiffness", "fracture": "stiffness", "memory": "stiffness",
    "ensemble": "studies", "sweep": "studies", "calibration": "studies",
    "export": "export", "elasticity": "elasticity",
}
LIBRARY_FORBIDDEN = ("CLI/", "nlohmann/")
# tools/<tool>/: a tool's own report code (tables, plots, JSON), beside the tool that alone uses it.
TOOL_FOLDERS = {d for d in os.listdir(os.path.join(ROOT, "tools")) if os.path.isdir(os.path.join(ROOT, "tools", d))
                and d.startswith("qrl_")}
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]([^">]+)[">]')


def sources():
    """{layer: [(path relative to ROOT, [(line number, included path)])]} for src/ and tools/."""
    found = collections.defaultdict(list)
    for top in ("src", "tools"):
        base = os.path.join(ROOT, top)
        for dirpath, _, files in os.walk(base):
            for name in sorted(files):
                if not name.endswith((".hpp", ".cpp")):
                    continue
                path = os.path.join(dirpath, name)
                rel = os.path.relpath(path, ROOT)
                layer = "tools" if top == "tools" else rel.split(os.sep)[1]
                includes = []
                with open(path, encoding="utf-8") as text:
                    for number, line in enumerate(text, 1):
                        m = INCLUDE.match(line)
                        if m:
                            includes.append((number, m.group(1)))
                found[layer].append((rel, includes))
    for layer in found:
        found[layer].sort()
    return found


def check(found):
    problems = []
    for layer, files in found.items():
        if layer != "tools" and layer not in LEVEL:
            problems.append(f"src/{layer}/: not a layer of the order (add it to tools/layers.py)")
            continue
        for rel, includes in files:
            for number, inc in includes:
                head = inc.split("/")[0]
                if layer not in ("app", "tools") and inc.startswith(LIBRARY_FORBIDDEN):
                    problems.append(f"{rel}:{number}: includes <{inc}>: the library must not need it")
                if head == "qrl":
                    stem = os.path.splitext(inc.split("/", 1)[1])[0]
                    if stem not in PUBLIC:
                        problems.append(f"{rel}:{number}: {inc} has no layer in tools/layers.py")
                        continue
                    target = PUBLIC[stem]
                elif head in LEVEL:
                    target = head
                elif head in TOOL_FOLDERS:
                    if layer != "tools":
                        problems.append(f"{rel}:{number}: includes {inc}: a tool's own code is for that tool")
                    continue
                else:
                    continue  # a system or third-party header
                if layer == "tools":
                    continue  # tools may use every layer
                if target == "app" and layer != "app":
                    problems.append(f"{rel}:{number}: includes {inc}: only tools use the app layer")
                elif LEVEL[target] > LEVEL[layer]:
                    problems.append(f"{rel}:{number}: includes {inc}: {layer} is below {target}")
    public_dir = os.path.join(ROOT, "include", "qrl")
    for name in sorted(os.listdir(public_dir)):
        if not name.endswith(".hpp"):
            continue
        if name[:-4] not in PUBLIC:
            problems.append(f"include/qrl/{name}: no layer in tools/layers.py")
            continue
        own = PUBLIC[name[:-4]]
        with open(os.path.join(public_dir, name), encoding="utf-8") as text:
            for number, line in enumerate(text, 1):
                m = INCLUDE.match(line)
                if not m or not m.group(1).startswith("qrl/"):
                    continue
                target = PUBLIC.get(os.path.splitext(m.group(1)[4:])[0])
                if target is not None and LEVEL[target] > LEVEL[own] and name != "qrl.hpp":
                    problems.append(f"include/qrl/{name}:{number}: includes {m.group(1)}: "
                                    f"{own} is below {target}")
    return problems


def check_bindings():
    """python/ (the module qrl._qrl) is a user of the installed library: it includes the public
    headers (qrl/...), pybind11 and its own files, never a layer's internals or the app layer."""
    problems = []
    base = os.path.join(ROOT, "python")
    if not os.path.isdir(base):
        return problems
    for name in sorted(os.listdir(base)):
        if not name.endswith((".hpp", ".cpp")):
            continue
        with open(os.path.join(base, name), encoding="utf-8") as text:
            for number, line in enumerate(text, 1):
                m = INCLUDE.match(line)
                if m and (m.group(1).split("/")[0] in LEVEL or m.group(1).startswith(LIBRARY_FORBIDDEN)):
                    problems.append(f"python/{name}:{number}: includes {m.group(1)}: the bindings "
                                    "use the public API (qrl/...) only")
    return problems


def public_closure():
    """{public header stem: the layers it brings in}: its own and those of the public headers it
    includes, transitively (qrl/ensemble.hpp brings studies and stiffness, ...)."""
    direct = {}
    for stem in PUBLIC:
        path = os.path.join(ROOT, "include", "qrl", stem + ".hpp")
        found = []
        if os.path.exists(path):
            with open(path, encoding="utf-8") as text:
                for line in text:
                    m = INCLUDE.match(line)
                    if m and m.group(1).startswith("qrl/"):
                        found.append(os.path.splitext(m.group(1)[4:])[0])
        direct[stem] = found
    closure = {}
    for stem in PUBLIC:
        seen, todo = set(), [stem]
        while todo:
            s = todo.pop()
            if s in seen or s not in PUBLIC:
                continue
            seen.add(s)
            todo.extend(direct.get(s, []))
        closure[stem] = {PUBLIC[s] for s in seen}
    return closure


def layer_edges(found):
    """{(user, used)}: the layers each layer's files include, a public header counted as the layers
    it brings in."""
    closure = public_closure()
    edges = set()
    for layer, files in found.items():
        for _, includes in files:
            for _, inc in includes:
                head = inc.split("/")[0]
                if head == "qrl" and "/" in inc:
                    targets = closure.get(os.path.splitext(inc.split("/", 1)[1])[0], set())
                else:
                    targets = {head} if head in LEVEL else set()
                edges.update((layer, t) for t in targets if t != layer)
    return edges


def picture(found):
    """The gnuplot script of the picture: the chain top to bottom, parallel, linalg and elasticity beside it, the tools
    under app, each box with its role, units (file stems) and public headers, and on the left an
    arrow from each row to the next (the direction of flow); each box says which layers it uses. Only the tree's own names reach
    gnuplot, each checked to be a plain identifier and quoted."""
    width, left, box_w, side_w = 1240, 170, 640, 390
    row_h, gap = 92, 22
    rows = CHAIN + ["tools"]
    y_of = {name: 40 + i * (row_h + gap) for i, name in enumerate(rows)}
    height = y_of["tools"] + row_h + 40
    side_x = left + box_w + 30

    def plain(text):
        if not re.fullmatch(r"[A-Za-z0-9_ ,.:;()/+=→ΞΣηνκ'·-]*", text):
            raise SystemExit(f"tools/layers.py: unexpected characters in {text!r}")
        return text.replace("\\", "\\\\").replace('"', '\\"')

    def units(layer):
        stems = []
        for rel, _ in found.get(layer, []):
            stem = os.path.splitext(os.path.basename(rel))[0]
            if stem not in stems:
                stems.append(stem)
        return stems

    def headers(layer):
        return [f"qrl/{k}.hpp" for k, v in sorted(PUBLIC.items()) if v == layer]

    def wrap(words, chars):
        lines, line = [], ""
        for w in words:
            if line and len(line) + 2 + len(w) > chars:
                lines.append(line + ",")
                line = w
            else:
                line = f"{line}, {w}" if line else w
        if line:
            lines.append(line)
        return lines

    out = [f'set terminal pngcairo size {width},{height} font "DejaVu Sans,10"',
           "set output ARG1",
           "unset border; unset tics; unset key",
           "set lmargin 0; set rmargin 0; set tmargin 0; set bmargin 0",
           f"set xrange [0:{width}]; set yrange [{height}:0]"]
    objects = [0]

    def rect(x, y, w, h, fill, dashed):
        objects[0] += 1
        dash = " dashtype 2" if dashed else ""
        out.append(f'set object {objects[0]} rect from {x},{y} to {x + w},{y + h} fc rgb "{fill}" '
                   f'fs solid 1.0 border lc rgb "#2b5d8a" lw 1.5{dash} back')

    def label(text, x, y, size=10, bold=False, colour="#333333"):
        font = "DejaVu Sans Bold" if bold else "DejaVu Sans"
        out.append(f'set label "{plain(text)}" at {x},{y} left font "{font},{size}" tc rgb "{colour}" '
                   'noenhanced front')

    def box(x, y, w, h, name, dashed=False):
        rect(x, y, w, h, "#f2f2f2" if name in ("app", "tools") else "#e8f0fa", dashed)
        label(name if name == "tools" else f"{name}   src/{name}/", x + 10, y + 16, 12, True)
        role = "shells: parse, call the library, write; their own reports in tools/NAME/" if name == "tools" else ROLE[name]
        chars = int(w / 6.6)
        lines = wrap(role.split(", "), chars) if len(role) > chars else [role]
        lines += wrap(units(name), chars)
        pub = headers(name)
        if pub:
            lines += wrap(["public: " + pub[0]] + pub[1:], chars)
        used = sorted((t for u, t in edges if u == name), key=lambda t: (LEVEL[t], t))
        if used:
            lines += wrap(["uses: " + used[0]] + used[1:], chars)
        for k, text in enumerate(lines[: int((h - 26) // 12)]):
            label(text, x + 10, y + 33 + 12 * k, 9, colour="#333333" if k == 0 else "#555555")

    edges = layer_edges(found)
    label("qrl: the layers of the tree (tools/layers.py draws it from the includes; "
          "flow from top to bottom, no include upward)", 20, 20, 11)
    for name in rows:
        box(left, y_of[name], box_w, row_h, name, dashed=name == "app")
    for side, row in BESIDE.items():
        box(side_x, y_of[row], side_w, row_h, side)

    # The direction of flow: an arrow from each row to the next (what each layer uses is in its box).
    for upper, lower in zip(rows, rows[1:]):
        x = left + box_w / 2
        out.append(f'set arrow from {x},{y_of[upper] + row_h} to {x},{y_of[lower]} head size 7,25 '
                   'filled lc rgb "#2b5d8a" lw 1.5')
    for side, row in BESIDE.items():
        users = sorted(u for u, t in edges if t == side)
        for k, text in enumerate(wrap(["used by: " + users[0]] + users[1:], int(side_w / 6.6))):
            label(text, side_x, y_of[row] + row_h + 12 + 10 * k, 8, colour="#555555")
    out.append("plot NaN notitle")
    return "\n".join(out) + "\n"


def render(gp, png):
    """Runs gnuplot on the script file gp, the output file png given as its argument ARG1 (data,
    never code)."""
    import subprocess
    subprocess.run(["gnuplot", "-c", gp, png], check=True)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="exit 1 for an include against the order")
    parser.add_argument("--draw", metavar="BASE", help="write BASE.gp (the picture's gnuplot script) "
                        "and BASE.png (drawn by gnuplot)")
    parser.add_argument("--compare", metavar="GP", help="exit 1 unless GP is the picture of this tree")
    args = parser.parse_args()
    if not (args.check or args.draw or args.compare):
        parser.error("nothing to do: give --check, --draw BASE or --compare GP")
    found = sources()
    status = 0
    if args.check:
        problems = check(found) + check_bindings()
        for p in problems:
            print(p, file=sys.stderr)
        if problems:
            status = 1
        else:
            print(f"layers: {sum(len(f) for f in found.values())} files, every include in order")
    script = picture(found)
    if args.draw:
        with open(args.draw + ".gp", "w", encoding="utf-8") as out:
            out.write(script)
        render(args.draw + ".gp", args.draw + ".png")
    if args.compare:
        with open(args.compare, encoding="utf-8") as existing:
            if existing.read() != script:
                print(f"{args.compare} is not the picture of this tree: run tools/layers.py --draw "
                      f"{os.path.splitext(args.compare)[0]}", file=sys.stderr)
                status = 1
    return status


if __name__ == "__main__":
    sys.exit(main())
