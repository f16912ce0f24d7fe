"""Rerun the reference scenes and compare their numbers with outputs made earlier.

    /usr/bin/python3 scripts/compare_reference.py REF_DIR [--work DIR] [--rtol 1e-10] [--only NAME]

REF_DIR holds one folder per run below (ps8-rate-dependent, ..., slope), written by the same
commands with an earlier version of the code.  Each run is repeated, one after the other, into
a temporary folder (or --work DIR); then every CSV of the reference folder (history.csv,
newton.csv, the triaxial sub-runs, the slope's profiles) is compared column by column, and
every number of every summary.json leaf by leaf, in the same key order (wall times skipped;
strings such as paths are not numbers); the run must also have written the same file names.
CSV differences are relative to each column's largest magnitude, summary differences to the
larger magnitude of the two values.  Prints one line per file with its largest relative
difference and exits 1 when any exceeds --rtol (or a column, key, row count or NaN pattern
differs), 0 otherwise.
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
PS8 = ["plane-strain", "--mesh-size", "8", "--quiet"]
RUNS = {
    "ps8-rate-dependent": PS8 + ["--model", "rate-dependent"],
    "ps8-rate-independent": PS8 + ["--model", "rate-independent"],
    "ps8-no-dilatancy": PS8 + ["--model", "no-dilatancy"],
    "ps140x40-8": PS8 + ["--scene", "plane_strain_140x40"],
    "triax": ["triaxial", "--rates", "--ablation"],
    "slope": ["slope", "--angle", "23"],
}
SKIPPED_KEYS = ("wall_time_s", "peak_memory_per_rank_MB")    # machine state, not results


def rerun(name, out):
    """One reference command into folder `out` (serial, from the repository root)."""
    cmd = [sys.executable, "-m", "fenics_granular", *RUNS[name], "--out", str(out)]
    env = {k: v for k, v in os.environ.items() if k != "PETSC_DIR"}
    proc = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True)
    if proc.returncode != 0:
        raise SystemExit(f"{name}: {' '.join(cmd)} failed "
                         f"({proc.returncode}):\n{proc.stderr[-2000:]}")


def read_columns(path):
    """CSV -> {column: float array}; non-numeric cells become NaN."""
    with path.open(newline="") as f:
        rows = list(csv.reader(f))
    return {name: np.array([_number(r[k]) for r in rows[1:]]) for k, name in enumerate(rows[0])}


def _number(text):
    try:
        return float(text)
    except ValueError:
        return math.nan


def compare_csv(new_path, ref_path):
    """(values compared, largest relative difference, problem or None)."""
    if not new_path.exists():
        return 0, math.inf, "missing"
    new, ref = read_columns(new_path), read_columns(ref_path)
    if list(new) != list(ref):
        return 0, math.inf, f"columns differ: {sorted(set(new) ^ set(ref))}"
    worst, count = 0.0, 0
    for name, b in ref.items():
        a = new[name]
        if a.shape != b.shape:
            return count, math.inf, f"{name}: {len(a)} rows, reference {len(b)}"
        if not np.array_equal(np.isfinite(a), np.isfinite(b)):
            return count, math.inf, f"{name}: NaN pattern differs"
        finite = np.isfinite(b)
        scale = np.abs(b[finite]).max(initial=0.0)
        if scale > 0:
            worst = max(worst, float(np.abs(a[finite] - b[finite]).max()) / scale)
        count += int(finite.sum())
    return count, worst, None


def numbers(tree, prefix=""):
    """{key path: value} of the numeric leaves (and None) of a JSON tree, wall times left out."""
    if isinstance(tree, dict):
        items = [(k, v) for k, v in tree.items() if k not in SKIPPED_KEYS]
    elif isinstance(tree, list):
        items = list(enumerate(tree))
    elif tree is None or (isinstance(tree, (int, float)) and not isinstance(tree, bool)):
        return {prefix: tree}
    else:
        return {}
    out = {}
    for k, v in items:
        out.update(numbers(v, f"{prefix}/{k}"))
    return out


def compare_json(new_path, ref_path):
    """(values compared, largest relative difference, problem or None)."""
    if not new_path.exists():
        return 0, math.inf, "missing"
    new, ref = (numbers(json.loads(p.read_text())) for p in (new_path, ref_path))
    if list(new) != list(ref):
        extra = sorted(set(new) ^ set(ref))[:5]
        return 0, math.inf, f"keys differ: {extra}" if extra else "keys in another order"
    worst = 0.0
    for key, b in ref.items():
        a = new[key]
        if (a is None) != (b is None):
            return len(ref), math.inf, f"{key}: {a} against {b}"
        if b is not None and a != b:
            worst = max(worst, abs(a - b) / max(abs(a), abs(b)))
    return len(ref), worst, None


def compare_files(ref_dir, new_dir):
    """(files, 0, problem or None): the run wrote the same set of files as the reference."""
    ref, new = ({p.relative_to(d) for p in d.rglob("*") if p.is_file()} for d in (ref_dir, new_dir))
    problem = None if ref == new else f"files differ: {sorted(map(str, ref ^ new))[:5]}"
    return len(ref), 0.0, problem


def compare_run(name, ref_dir, new_dir):
    """Rows (file, values, largest relative difference, problem) of one run."""
    rows = [(f"{name}/ (file names)", *compare_files(ref_dir, new_dir))]
    for ref_path in sorted(ref_dir.rglob("*.csv")) + sorted(ref_dir.rglob("summary.json")):
        rel = ref_path.relative_to(ref_dir)
        check = compare_json if ref_path.suffix == ".json" else compare_csv
        rows.append((f"{name}/{rel}", *check(new_dir / rel, ref_path)))
    return rows


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("reference", type=Path, help="folder with one sub-folder per reference run")
    parser.add_argument("--work", type=Path, help="where to rerun (default: a temporary folder)")
    parser.add_argument("--rtol", type=float, default=1e-10, help="allowed relative difference")
    parser.add_argument("--only", nargs="+", choices=sorted(RUNS), help="rerun only these")
    args = parser.parse_args(argv)
    work = args.work or Path(tempfile.mkdtemp(prefix="compare_reference_"))
    rows = []
    for name in args.only or RUNS:
        print(f"running {name}: fenics_granular {' '.join(RUNS[name])}", flush=True)
        rerun(name, work / name)
        rows += compare_run(name, args.reference / name, work / name)
    width = max(len(r[0]) for r in rows)
    print(f"\n{'file':<{width}}  {'values':>7}  max rel diff  status")
    failed = 0
    for path, count, worst, problem in rows:
        bad = problem is not None or worst > args.rtol
        failed += bad
        status = problem or ("MISMATCH" if bad else "ok")
        print(f"{path:<{width}}  {count:7d}  {worst:12.3e}  {status}")
    print(f"\n{len(rows) - failed} of {len(rows)} files within rtol = {args.rtol:g} (reruns in "
          f"{work})")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
