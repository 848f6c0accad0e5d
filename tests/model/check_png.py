#!/usr/bin/python3
"""Runs a plot command and checks that it wrote a non-empty PNG.
Usage: check_png.py OUT.png COMMAND [ARGS...]"""
import os
import subprocess
import sys

png, command = sys.argv[1], sys.argv[2:]
if os.path.exists(png):
    os.remove(png)
status = subprocess.call(command)
if status != 0:
    sys.exit(f"plot command failed with status {status}")
with open(png, "rb") as handle:
    head = handle.read(8)
if head != b"\x89PNG\r\n\x1a\n" or os.path.getsize(png) < 1000:
    sys.exit(f"{png}: not a non-empty PNG")
print(f"ok: {png} ({os.path.getsize(png)} bytes)")
