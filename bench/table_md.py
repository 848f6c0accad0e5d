#!/usr/bin/python3
"""Prints columns of a `jamflow collect` table as a markdown table, values with their errors.

  table_md.py TABLE.csv COLUMN [COLUMN ...]
A column X with a companion X_err is printed as "mean +- err"; numbers to 4 significant digits.
"""
import csv
import sys


def cell(row, col):
    value = row[col]
    try:
        text = f"{float(value):.4g}"
    except ValueError:
        return value
    err = row.get(col + "_err")
    return f"{text} +- {float(err):.2g}" if err not in (None, "") else text


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    with open(sys.argv[1], newline="") as f:
        rows = list(csv.DictReader(f))
    cols = sys.argv[2:]
    missing = [c for c in cols if rows and c not in rows[0]]
    if missing:
        sys.exit(f"table_md: no column {', '.join(missing)} in {sys.argv[1]}")
    print("| " + " | ".join(cols) + " |")
    print("|" + "---|" * len(cols))
    for r in rows:
        print("| " + " | ".join(cell(r, c) for c in cols) + " |")


if __name__ == "__main__":
    main()
