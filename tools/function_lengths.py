#!/usr/bin/env python3
"""The functions longer than a limit in qrl's C++ outside tests (the brief: a function reads as one
step, <= ~80 lines), longest first.

    python3 tools/function_lengths.py [--limit 80] [--check] [PATH ...]   # default: src tools python

A function is counted from the line of its opening brace's signature to its closing brace, lambdas
and local classes inside it included. The scan strips comments, string and character literals
(raw strings too), then follows the braces: a brace whose head (the text since the last ';', '{'
or '}') has a parameter list and is not a control statement opens a function when no function is
open; namespace, class, struct, enum and initializer braces do not. --check exits 1 when any
function passes the limit.
"""
import os
import re
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.join(HERE, "..")
CONTROL = re.compile(r"^\s*(?:\}\s*)?(if|for|while|switch|catch|else|do|return)\b")
SCOPE = re.compile(r"\b(namespace|class|struct|enum|union)\b[^()]*$")


def strip(text):
    """The text with comments and literals blanked (newlines kept, so line numbers stay)."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            i = n if j < 0 else j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append("\n" * text.count("\n", i, j))
            i = j
        elif c == "R" and text.startswith('R"', i) and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")):
            k = text.find("(", i + 2)
            close = ")" + text[i + 2:k] + '"'
            j = text.find(close, k)
            j = n if j < 0 else j + len(close)
            out.append('""' + "\n" * text.count("\n", i, j))
            i = j
        elif c in "\"'":
            if c == "'" and i > 0 and text[i - 1].isalnum():  # a digit separator (1'000)
                i += 1
                continue
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            out.append(c + c)
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def functions(path):
    """(name, first line, last line) of every function of the file."""
    text = strip(open(path, encoding="utf-8").read())
    stack, found, head, line, head_line = [], [], "", 1, 1
    for c in text:
        if c == "\n":
            line += 1
        if c == "{":
            h = " ".join(head.split())
            kind = "block"
            in_function = any(k == "function" for k, _, _ in stack)
            if not in_function and "(" in h and not CONTROL.match(h) and not SCOPE.search(h.split("(")[0]):
                kind = "function"
            elif SCOPE.search(h):
                kind = "scope"
            start = head_line if kind == "function" else line
            stack.append((kind, start, h))
            head = ""
        elif c == "}":
            if stack:
                kind, start, h = stack.pop()
                if kind == "function":
                    name = re.findall(r"([~\w:]+)\s*\(", h)
                    found.append((name[0] if name else h[:40], start, line))
            head = ""
        elif c == ";":
            head = ""
        else:
            if not head.strip() and not c.isspace():
                head_line = line
            head += c
    return found


def main(argv):
    limit, check, paths = 80, False, []
    args = iter(argv)
    for a in args:
        if a == "--limit":
            limit = int(next(args))
        elif a == "--check":
            check = True
        else:
            paths.append(a)
    paths = paths or [os.path.join(ROOT, p) for p in ("src", "tools", "python")]
    long = []
    for top in paths:
        for folder, _, files in os.walk(top):
            for f in files:
                if f.endswith((".cpp", ".hpp", ".h", ".cc")):
                    p = os.path.join(folder, f)
                    for name, first, last in functions(p):
                        if last - first + 1 > limit:
                            long.append((last - first + 1, os.path.relpath(p, ROOT), first, name))
    for length, path, first, name in sorted(long, reverse=True):
        print(f"{length:5d}  {path}:{first}  {name}")
    print(f"{len(long)} functions over {limit} lines")
    return 1 if check and long else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
