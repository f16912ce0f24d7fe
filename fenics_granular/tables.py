"""Small CSV / Markdown table helpers shared by scenes and studies (stdlib + numpy only)."""
from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np

from . import files


def write_csv(path, columns, mode="w"):
    """Write equal-length 1D `columns` (name -> sequence) to `path`; `mode="a"` appends rows
    without the header when the file exists (for per-step logs: one write(2) of whole rows, so a
    kill leaves at most a partial last row, which `stepping.truncate_csv` drops on restart).
    `mode="w"` replaces the file atomically."""
    path = Path(path)
    header = mode == "w" or not path.exists() or path.stat().st_size == 0
    text = csv_text(columns, header)
    if mode == "a":
        files.append(path, text)
    else:
        files.write_atomic(path, text)


def csv_text(columns, header=True):
    """The CSV text of equal-length 1D `columns` (name -> sequence), with its header row."""
    names = list(columns)
    rows = zip(*(np.atleast_1d(np.asarray(columns[n])) for n in names))
    buf = io.StringIO(newline="")
    w = csv.writer(buf)
    if header:
        w.writerow(names)
    for row in rows:
        w.writerow([_fmt(v) for v in row])
    return buf.getvalue()


def _fmt(v):
    if isinstance(v, (float, np.floating)):
        return repr(float(v))
    if isinstance(v, (np.integer, np.bool_)):
        return str(v.item())
    return str(v)


def read_csv(path):
    """Read a CSV written by `write_csv` into name -> numpy array (floats where possible)."""
    with Path(path).open(newline="") as f:
        rows = list(csv.reader(f))
    out = {}
    for k, name in enumerate(rows[0]):
        col = [r[k] for r in rows[1:]]
        try:
            out[name] = np.array([float(v) for v in col])
        except ValueError:
            out[name] = np.array(col)
    return out


def markdown(rows, names=None):
    """A GitHub Markdown table from a list of dicts."""
    names = names or list(rows[0])
    lines = ["| " + " | ".join(names) + " |", "|" + "---|" * len(names)]
    for r in rows:
        lines.append("| " + " | ".join(_md(r.get(n, "")) for n in names) + " |")
    return "\n".join(lines) + "\n"


def _md(v):
    if isinstance(v, (float, np.floating)):
        return f"{float(v):.4g}"
    return str(v)
