#!/usr/bin/env python3
"""Lists C++ source files and functions longer than a limit.

Usage: scripts/long_functions.py [--file-lines N] [--function-lines N] [--check] DIR...

With --check it exits 1 when anything is over a limit (CI and the ctest
`source_sizes` run it that way, so a long unit is cut when it is written).

A brace-matching scan, not a parser: comments, string and character literals
are blanked out, then every '{' whose preceding text (back to the last ';',
'{' or '}') ends in ')' plus qualifiers and does not start with a control
keyword opens a function, unless it lies inside another function (lambdas
and local classes count towards their enclosing function). A function's
length is the lines from its signature to its closing brace. Good enough to
find the long ones; a constructor's brace-initialised member can cut its
count short.
"""
import argparse
import os
import re
import sys

CONTROL = re.compile(r"^\s*(if|for|while|switch|catch|do|else|return|case)\b")
QUALIFIED_CALL_END = re.compile(
    r"\)\s*(const|noexcept|override|final|mutable|&|&&|\s|->\s*[\w:<>,\s\*&]+)*$")


def blank(text):
    """Comments and literals replaced by spaces (newlines kept)."""
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif text.startswith('R"', i) and (i == 0 or not text[i - 1].isalnum()):
            m = re.match(r'R"([^(]*)\(', text[i:])
            if not m:
                out.append(c)
                i += 1
                continue
            end = ")" + m.group(1) + '"'
            j = text.find(end, i + m.end())
            j = n if j < 0 else j + len(end)
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c in "\"'":
            if c == "'" and i > 0 and text[i - 1].isalnum():  # 1'000 digit separator
                out.append(" ")
                i += 1
                continue
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            out.append(" " * (min(j + 1, n) - i))
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def functions(path):
    text = blank(open(path, encoding="utf-8", errors="replace").read())
    stack = []  # Per open brace: True when it opens a function (or is inside one).
    last_stop = 0
    result = []
    for i, c in enumerate(text):
        if c == "{":
            inside = bool(stack) and stack[-1][0]
            header = text[last_stop:i]
            is_function = False
            if not inside and not CONTROL.match(header) and QUALIFIED_CALL_END.search(header):
                is_function = True
            if inside:
                stack.append((True, None, None))
            elif is_function:
                start = last_stop + len(header) - len(header.lstrip())
                name = re.sub(r"\s+", " ", header.strip())
                name = name.split("(")[0].split()[-1] if "(" in name else name
                stack.append((True, start, name))
            else:
                stack.append((False, None, None))
            last_stop = i + 1
        elif c == "}":
            if stack:
                inside, start, name = stack.pop()
                if start is not None:
                    first = text.count("\n", 0, start) + 1
                    last = text.count("\n", 0, i) + 1
                    result.append((name, first, last - first + 1))
            last_stop = i + 1
        elif c == ";":
            last_stop = i + 1
    return result


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--file-lines", type=int, default=600)
    ap.add_argument("--function-lines", type=int, default=80)
    ap.add_argument("--check", action="store_true", help="exit 1 when anything is over a limit")
    ap.add_argument("dirs", nargs="+")
    args = ap.parse_args()
    files = []
    for d in args.dirs:
        for root, _, names in os.walk(d):
            files += [os.path.join(root, f) for f in names if f.endswith((".cc", ".h"))]
    files.sort()
    over = 0
    print(f"Files over {args.file_lines} lines:")
    for f in files:
        lines = sum(1 for _ in open(f, encoding="utf-8", errors="replace"))
        if lines > args.file_lines:
            print(f"  {lines:5d}  {f}")
            over += 1
    print(f"Functions over {args.function_lines} lines:")
    for f in files:
        for name, first, length in functions(f):
            if length > args.function_lines:
                print(f"  {length:5d}  {f}:{first}  {name}")
                over += 1
    return 1 if args.check and over else 0


if __name__ == "__main__":
    sys.exit(main())
