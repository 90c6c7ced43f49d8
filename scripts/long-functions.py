#!/usr/bin/env python3
"""Lists every function longer than N lines (default 120) in the C++ sources of core, fit, app
and device (tests and benchmarks are left out), longest first, and exits 1 when there is one.

    scripts/long-functions.py            # the library and tool sources, N = 120
    scripts/long-functions.py -n 80      # a lower limit
    scripts/long-functions.py FILE...    # these files only

A function's length runs from the first line of its declaration (template line or return type)
to its closing brace. The scanner is a heuristic brace matcher, not a parser: it blanks
comments, string, character and raw-string literals and preprocessor lines, walks namespaces,
classes and structs, and takes a brace that follows a parameter list (with its qualifiers, a
trailing return type or a constructor's initializer list) as a function body. Lambdas and local
classes count towards the function that holds them; a lambda assigned at namespace or class
scope counts as a function of the variable's name.
"""

import argparse
import os
import re
import subprocess
import sys

ROOTS = ("core", "fit", "app", "device")
CONTAINER = re.compile(r"\b(namespace|class|struct|union|extern)\b")
ACCESS = re.compile(r"^\s*(public|private|protected)\s*:(?!:)")


def blank(text):
    """Comments, literals and preprocessor lines replaced by spaces; newlines kept."""
    out = []
    i, n = 0, len(text)
    line_start = True
    while i < n:
        c = text[i]
        if line_start and c == "#":
            # a preprocessor line, with its backslash continuations
            while i < n and text[i] != "\n":
                if text[i] == "\\" and i + 1 < n and text[i + 1] == "\n":
                    out.append(" \n")
                    i += 2
                    continue
                out.append(" ")
                i += 1
            continue
        if c == "\n":
            out.append(c)
            line_start = True
            i += 1
            continue
        if not c.isspace():
            line_start = False
        if text.startswith("//", i):
            while i < n and text[i] != "\n":
                out.append(" ")
                i += 1
            continue
        if text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
            continue
        m = re.match(r'(?:u8|u|U|L)?R"([^(\s]*)\(', text[i:i + 40])
        if m and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")):
            end = text.find(")" + m.group(1) + '"', i + m.end())
            j = n if end < 0 else end + len(m.group(1)) + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
            continue
        if c == '"' or c == "'":
            if c == "'":
                # a digit separator (1'000) is not a character literal
                k = i
                while k > 0 and (text[k - 1].isalnum() or text[k - 1] in "_'"):
                    k -= 1
                if k < i and text[k].isdigit():
                    out.append(c)
                    i += 1
                    continue
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            j = min(j + 1, n)
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
            continue
        out.append(c)
        i += 1
    return "".join(out)


def strip_template_prefix(header):
    """`template <...>` heads removed (their `class`/`typename` are not a class body)."""
    while True:
        m = re.match(r"\s*template\s*<", header)
        if not m:
            return header
        depth, j = 1, m.end()
        while j < len(header) and depth:
            depth += {"<": 1, ">": -1}.get(header[j], 0)
            j += 1
        header = header[j:]


def depth_zero(header):
    """The header with every (...) group's contents removed, for keyword tests."""
    out, depth = [], 0
    for c in header:
        if c == "(":
            if depth == 0:
                out.append("(")
            depth += 1
        elif c == ")":
            depth -= 1
            if depth == 0:
                out.append(")")
        elif depth == 0:
            out.append(c)
    return "".join(out)


def function_name(header):
    """The qualified name in front of the parameter list, e.g. `Demo::run` or `operator()`."""
    h = strip_template_prefix(header)
    m = re.search(r"operator\s*(\(\s*\)|[^\s(]+)\s*\(", h)
    if m:
        prefix = re.search(r"([\w:~]*)operator\s*$", h[: m.start()] + "operator")
        return (prefix.group(1) if prefix else "") + "operator" + re.sub(r"\s", "", m.group(1))
    eq = re.search(r"(?<![=!<>])=(?!=)", depth_zero(h))
    if eq:  # a lambda held by a variable
        m = re.search(r"([\w:]+)\s*$", depth_zero(h)[: eq.start()])
        return m.group(1) if m else "<lambda>"
    m = re.search(r"([\w:~]+(?:\s*<[^()]*>)?)\s*\(", h)
    return re.sub(r"\s", "", m.group(1)) if m else "<function>"


def classify(header):
    """'container' (namespace, class body: look inside), 'function' or 'other' (skip)."""
    h = depth_zero(strip_template_prefix(header))
    before_paren = h.split("(", 1)[0]
    if re.search(r"\benum\b", before_paren):
        return "other"
    if CONTAINER.search(before_paren):
        return "container"
    if ")" not in h:
        return "other"  # a brace initializer
    eq = re.search(r"(?<![=!<>])=(?!=)", h)
    if eq and not h[eq.end():].lstrip().startswith("["):
        return "other"  # a variable initialized from a call or a list
    return "function"


def scan(path, text):
    """(name, first line, last line) of every function defined in the text."""
    s = blank(text)
    found = []
    line_of = [0] * (len(s) + 1)
    line = 1
    for i, c in enumerate(s):
        line_of[i] = line
        if c == "\n":
            line += 1
    line_of[len(s)] = line

    def match_brace(i):
        depth = 0
        for j in range(i, len(s)):
            if s[j] == "{":
                depth += 1
            elif s[j] == "}":
                depth -= 1
                if depth == 0:
                    return j
        return len(s) - 1

    def walk(start, end):
        head = start  # where the current declaration's text begins
        i = start
        paren = 0
        init_list = False  # inside a constructor's `: m_a(a), m_b{b}` list
        while i < end:
            c = s[i]
            if c == "(":
                paren += 1
            elif c == ")":
                paren -= 1
            elif paren == 0 and c in ";}":
                head, init_list = i + 1, False
            elif paren == 0 and c == ":" and s[i + 1:i + 2] != ":" and s[i - 1:i] != ":":
                text_so_far = s[head:i]
                if ACCESS.match(text_so_far + ":"):
                    head = i + 1
                elif ")" in depth_zero(strip_template_prefix(text_so_far)):
                    init_list = True
            elif paren == 0 and c == "{":
                prev = s[head:i].rstrip()
                if init_list and prev and (prev[-1].isalnum() or prev[-1] in "_>"):
                    i = match_brace(i) + 1  # a member's brace initializer
                    continue
                header = s[head:i]
                close = match_brace(i)
                kind = classify(header)
                if kind == "container":
                    walk(i + 1, close)
                elif kind == "function":
                    first = head + (len(header) - len(header.lstrip()))
                    found.append((function_name(header.strip()), line_of[first], line_of[close]))
                head, init_list = close + 1, False
                i = close + 1
                continue
            i += 1

    walk(0, len(s))
    return found


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("-n", "--lines", type=int, default=120, help="report functions longer than this (default 120)")
    ap.add_argument("files", nargs="*", help="files to scan (default: tracked sources of core, fit, app, device)")
    args = ap.parse_args()
    os.chdir(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
    files = args.files
    if not files:
        listed = subprocess.run(["git", "ls-files", "--", *[f"{r}/*.h" for r in ROOTS], *[f"{r}/*.cpp" for r in ROOTS]],
                                check=True, capture_output=True, text=True).stdout.split()
        files = [f for f in listed if "/tests/" not in f and not f.startswith("tests/")]
    long_ones = []
    for f in files:
        with open(f, encoding="utf-8", errors="replace") as fh:
            for name, first, last in scan(f, fh.read()):
                if last - first + 1 > args.lines:
                    long_ones.append((last - first + 1, f, first, name))
    for length, f, first, name in sorted(long_ones, key=lambda t: (-t[0], t[1], t[2])):
        print(f"{f}:{first}: {name} ({length} lines)")
    return 1 if long_ones else 0


if __name__ == "__main__":
    sys.exit(main())
