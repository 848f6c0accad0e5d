#!/usr/bin/python3
"""Every C++ source of the repository is formatted as .clang-format says (issue 16, item 6).

  tools/check_format.py [--root DIR] [--clang-format PROGRAM]

Runs `clang-format --dry-run --Werror` on each *.cpp / *.hpp / *.h under src, include, tests
and bench. Exit 0 when all are clean, 1 when some are not (their names, and clang-format's
first complaint for each, are printed), 2 when clang-format cannot be run. Reformat with
`clang-format -i FILE` (Debian 12's clang-format 14, the version .clang-format is tested with).
"""
import argparse
import os
import subprocess
import sys

FOLDERS = ("src", "include", "tests", "bench")
SUFFIXES = (".cpp", ".hpp", ".h")


def sources(root):
    for folder in FOLDERS:
        for base, dirs, files in os.walk(os.path.join(root, folder)):
            dirs[:] = sorted(d for d in dirs if not d.startswith("build"))
            for f in sorted(files):
                if f.endswith(SUFFIXES):
                    yield os.path.join(base, f)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--root", default=os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    ap.add_argument("--clang-format", default="clang-format")
    args = ap.parse_args()
    bad = []
    for path in sources(args.root):
        try:
            p = subprocess.run([args.clang_format, "--dry-run", "--Werror", path], capture_output=True, text=True)
        except OSError as e:
            print(f"check_format: cannot run {args.clang_format}: {e}", file=sys.stderr)
            return 2
        if p.returncode != 0:
            first = (p.stderr.strip().splitlines() or ["not clean"])[0]
            bad.append(f"{os.path.relpath(path, args.root)}: {first}")
    for line in bad:
        print(line)
    print(f"check_format: {len(bad)} file(s) not formatted" if bad else "check_format: all files formatted")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
