#!/usr/bin/env python3
"""tools/lint/function_length.py [--max N] DIR...

Lists every function defined in the C++ files (.cpp, .h) below the folders given that is
longer than N lines (default 150), longest first, as `LINES FILE:LINE NAME`, and exits 1 if
there is one. A function's length runs from the line its definition starts on to the line
of its closing brace, as Universal Ctags reads them (`--fields=+ne`); a lambda counts inside
the function that holds it. Exits 2 if ctags is missing or is not Universal Ctags.

Run from the repository's top folder:  python3 tools/lint/function_length.py src tools
"""
import argparse, os, subprocess, sys


def sources(dirs):
    for d in dirs:
        for root, _, files in os.walk(d):
            for f in sorted(files):
                if f.endswith((".cpp", ".h")):
                    yield os.path.join(root, f)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[2])
    ap.add_argument("--max", type=int, default=150, help="the longest a function may be, in lines")
    ap.add_argument("dirs", nargs="+")
    a = ap.parse_args()
    try:
        version = subprocess.run(["ctags", "--version"], capture_output=True, text=True).stdout
    except FileNotFoundError:
        version = ""
    if "Universal Ctags" not in version:
        print("function_length: needs Universal Ctags (Debian package universal-ctags)", file=sys.stderr)
        return 2
    files = list(sources(a.dirs))
    out = subprocess.run(["ctags", "--fields=+ne", "--c++-kinds=f", "--language-force=C++", "-o", "-"] + files,
                         capture_output=True, text=True, check=True).stdout
    long_ones = []
    for row in out.splitlines():
        cols = row.split("\t")
        if len(cols) < 4 or cols[0].startswith("__anon"):
            continue
        fields = dict(c.split(":", 1) for c in cols[3:] if ":" in c)
        if "line" in fields and "end" in fields:
            n = int(fields["end"]) - int(fields["line"]) + 1
            if n > a.max:
                long_ones.append((n, cols[1], int(fields["line"]), cols[0]))
    for n, f, line, name in sorted(long_ones, key=lambda r: (-r[0], r[1], r[2])):
        print(f"{n} {f}:{line} {name}")
    print(f"function_length: {len(files)} files, {len(long_ones)} functions over {a.max} lines",
          file=sys.stderr)
    return 1 if long_ones else 0


if __name__ == "__main__":
    sys.exit(main())
