#!/usr/bin/env python3
"""Times OVITO and MDAnalysis reading LAMMPS `dump custom` files, for
`hopper-fit bench reader --against-python` (which generates the files and runs this script).

Each reader reads every frame and touches the positions, so the whole file is parsed. The time
includes opening the file (both readers scan it for frame offsets first).

MDAnalysis's LAMMPS DumpReader needs the same atom count in every frame; on a dump whose
count changes (every hopper discharge) it fails, and the failure is recorded as such. Give it a
constant-count file (--constant-file) for a number.

Output: one JSON object per line on stdout with --json, else a table.
Set up with benches/setup_python.sh (a venv with ovito and MDAnalysis from PyPI).
"""

import argparse
import json
import os
import sys
import time
import warnings


def read_ovito(path):
    from ovito.io import import_file

    pipeline = import_file(path)
    frames = 0
    atoms = 0
    for i in range(pipeline.num_frames):
        data = pipeline.compute(i)
        pos = data.particles.positions
        atoms += len(pos)
        frames += 1
    return frames, atoms


def read_mdanalysis(path):
    import MDAnalysis as mda

    warnings.simplefilter("ignore")
    u = mda.Universe(path, format="LAMMPSDUMP")
    frames = 0
    atoms = 0
    for ts in u.trajectory:
        atoms += len(ts.positions)
        frames += 1
    return frames, atoms


READERS = {"ovito": read_ovito, "mdanalysis": read_mdanalysis}


def version(name):
    try:
        if name == "ovito":
            import ovito

            return ovito.version_string
        import MDAnalysis

        return MDAnalysis.__version__
    except Exception as e:  # noqa: BLE001 - reported, not hidden
        return f"unavailable: {e}"


def run(name, path, label):
    size = os.path.getsize(path)
    c0 = time.process_time()
    t0 = time.perf_counter()
    try:
        frames, atoms = READERS[name](path)
        err = None
    except Exception as e:  # noqa: BLE001 - the failure is the result
        frames, atoms, err = None, None, f"{type(e).__name__}: {e}"
    dt = time.perf_counter() - t0
    cpu = time.process_time() - c0
    out = {
        "reader": name,
        "version": version(name),
        "file": label,
        "path": path,
        "bytes": size,
        "seconds": dt,
        "cpu_seconds": cpu,
        "frames": frames,
        "atoms": atoms,
        "error": err,
    }
    if err is None and dt > 0:
        out["mb_per_s"] = size / 1e6 / dt
        out["frames_per_s"] = frames / dt
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--file", required=True, help="dump whose atom count changes")
    ap.add_argument("--constant-file", help="dump with a constant atom count (for MDAnalysis)")
    ap.add_argument("--readers", default="ovito,mdanalysis")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    results = []
    for name in a.readers.split(","):
        results.append(run(name, a.file, "changing"))
        if a.constant_file:
            results.append(run(name, a.constant_file, "constant"))
    for r in results:
        if a.json:
            print(json.dumps(r), flush=True)
        else:
            rate = f"{r['mb_per_s']:.1f} MB/s" if r["error"] is None else r["error"]
            print(f"{r['reader']:<11} {r['file']:<9} {r['seconds']:8.2f} s  {rate}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
