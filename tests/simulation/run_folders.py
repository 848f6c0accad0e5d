"""What the run-level test scripts (faults.py, soak.py) read of a run folder and its processes."""
import csv
import os


def rows(path):
    """The rows of a CSV file, header first; [] when it cannot be read (not written yet)."""
    try:
        with open(path) as f:
            return list(csv.reader(f))
    except OSError:
        return []


def processes_naming(run_dir, executable_prefix=""):
    """Sorted pids of the processes whose command line names run_dir and whose executable's
    name starts with executable_prefix (any process when it is empty: mpiexec too)."""
    pids = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/cmdline", "rb") as f:
                argv = f.read().split(b"\0")
        except OSError:
            continue
        if argv and os.path.basename(argv[0].decode(errors="replace")).startswith(executable_prefix) and \
                run_dir.encode() in b" ".join(argv):
            pids.append(int(entry))
    return sorted(pids)
