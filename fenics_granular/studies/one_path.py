"""`study one-path`: does a plane-strain scene take one path, whatever the ranks and the load?

Runs the scene (`--scene`, default plane_strain_gradient; `--mesh-size`, default the scene's)
three times as `plane-strain` subprocesses: one run on one rank, then two runs on N ranks
(`--np`, default 2) started at the same time, so each runs beside another job (on a 2-core
machine, oversubscribed: that is the point).  The 1-rank run goes first so that the pair finds
the forms compiled (two jobs compiling one form at once wait on each other in FFCx's JIT, 10 s
at most).  Then compares their history.csv row by row: the largest
difference in σ1/σ3 over the whole history relative to its scale (max |σ1/σ3|), the first row
above 1e-8 (a row that only one run has counts as a difference), whether the Newton counts and
cut-backs of every step are equal, and the final band width and angle.

The regularised law has one path: its runs agree to ~1e-14 (docs/internal_length.md, "One
path").  The local law does not: MUMPS's parallel factorisation sums in the order messages
arrive, and past the band the 1e-15 differences grow (docs/benchmarks.md, "Reproducible runs
on N ranks"), so `--scene plane_strain` shows runs that part.  Every run is made afresh (none
is reused: the pair must have run at the same time).

Writes DIR/one_path.csv (one row per pair of runs), DIR/one_path.md (the runs, the pairs, the
verdict) and the runs in DIR/runs/.  Exit status 0 when every pair agrees to 1e-8, 1 otherwise
(or when a run failed): a result, reported as such, not an error.
"""
from __future__ import annotations

import os
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from ..tables import markdown, write_csv
from .runs import run_plane_strain

TOL = 1e-8                   # the criterion of issue 29: relative to the scale of σ1/σ3
RUN_COLUMNS = ("run", "ranks", "ok", "started_s", "wall_time_s", "load_at_start", "steps",
               "newton_iterations_total", "cut_backs", "residual_sigma1_sigma3",
               "band_width_mm", "band_angle_deg", "reason")
PAIR_COLUMNS = ("run_a", "run_b", "rows_a", "rows_b", "max_rel_diff_sigma1_sigma3",
                "first_step_above_tol", "axial_strain_at_first", "newton_equal",
                "cut_backs_equal", "band_width_a_mm", "band_width_b_mm", "band_angle_a_deg",
                "band_angle_b_deg", "agree")


def run(args):
    scene = args.scene or "plane_strain_gradient"
    ranks = args.ranks if args.ranks > 1 else 2
    runs = run_three(args.out / "runs", scene, args.mesh_size, ranks)
    rows = [run_row(label, r) for label, r in runs.items()]
    labels = list(runs)
    pairs = [pair_row(a, b, runs[a], runs[b]) for i, a in enumerate(labels)
             for b in labels[i + 1:]]
    write_csv(args.out / "one_path.csv", {c: [p[c] for p in pairs] for c in PAIR_COLUMNS})
    verdict = verdict_line(rows, pairs)
    (args.out / "one_path.md").write_text(report(scene, args.mesh_size, rows, pairs, verdict))
    for p in pairs:
        print("one-path: " + "  ".join(f"{c} {_fmt(p[c])}" for c in PAIR_COLUMNS), flush=True)
    print(f"one-path: {verdict}", flush=True)
    return 0 if all(r["ok"] for r in rows) and all(p["agree"] for p in pairs) else 1


def run_three(root, scene, mesh_size, ranks):
    """{label: result of `run_plane_strain` with `started_s` (from the first start) and the
    1-minute load average at its start}, the pair's labels first.  They run in the other
    order: one run on one rank, then two on `ranks` at once."""
    stem = Path(scene).stem
    h = "" if mesh_size is None else f"_h{mesh_size:g}"
    t0 = time.time()

    def one(label, n):
        started, load = time.time() - t0, os.getloadavg()[0]
        res = run_plane_strain(Path(root) / f"{stem}{h}_{label}", scene=scene,
                               mesh_size=mesh_size, ranks=n, timeout=timeout(mesh_size),
                               reuse=False)
        return {**res, "ranks": n, "started_s": started, "load_at_start": load}

    first = one("np1", 1)                               # first: it compiles the forms
    pair = (f"np{ranks}_a", f"np{ranks}_b")
    with ThreadPoolExecutor(max_workers=2) as pool:     # the pair starts at the same time
        futures = [pool.submit(one, label, ranks) for label in pair]
        out = {label: f.result() for label, f in zip(pair, futures)}
    return {**out, "np1": first}                        # the pair first (`overlap`)


def timeout(mesh_size):
    """Seconds allowed per run: 1 h, and 8 h / h[mm]² on fine meshes.  A 2-rank 1 mm run
    took 546 s alone; side by side with another and other jobs on 2 cores the 4 mm pair took
    4.6× a single 2-rank run's time and 15× the 1-rank run's (docs/studies.md)."""
    return max(3600.0, 8 * 3600.0 / (mesh_size or 4.0) ** 2)


def compare(a, b, tol=TOL):
    """Row by row, histories `a` and `b` (history.csv as name -> array): the largest
    |Δ σ1/σ3| over the scale max |σ1/σ3| of both (over the rows both have), the index of the
    first row above `tol` (NaN and a row only one history has count as differences; None: no
    such row) and whether the Newton iterations and cut-backs of every row are equal."""
    sa, sb = a["sigma1_sigma3"], b["sigma1_sigma3"]
    n = min(len(sa), len(sb))
    rel = np.abs(sa[:n] - sb[:n]) / max(np.abs(sa).max(), np.abs(sb).max())
    above = np.flatnonzero(~(rel <= tol))
    first = int(above[0]) if above.size else (None if len(sa) == len(sb) else n)
    same = {k: len(a[k]) == len(b[k]) and bool(np.all(a[k] == b[k]))
            for k in ("newton_iterations", "cuts")}
    return {"max_rel_diff": float(rel.max()), "first_row": first,
            "newton_equal": same["newton_iterations"], "cuts_equal": same["cuts"]}


def pair_row(label_a, label_b, ra, rb):
    """The one_path.csv row of runs `ra` and `rb` (results of `run_plane_strain`)."""
    row = {"run_a": label_a, "run_b": label_b}
    for k, r in (("a", ra), ("b", rb)):
        s = r["summary"] or {}
        row[f"rows_{k}"] = 0 if r["history"] is None else len(r["history"]["step"])
        row[f"band_width_{k}_mm"] = 1e3 * _num(s.get("band_width_m"))
        row[f"band_angle_{k}_deg"] = _num(s.get("band_angle_deg"))
    if ra["history"] is None or rb["history"] is None:
        return {**row, "max_rel_diff_sigma1_sigma3": float("nan"), "first_step_above_tol": 0,
                "axial_strain_at_first": float("nan"), "newton_equal": False,
                "cut_backs_equal": False, "agree": False}
    c = compare(ra["history"], rb["history"])
    longer = max((ra["history"], rb["history"]), key=lambda h: len(h["step"]))
    first = c["first_row"]
    return {**row, "max_rel_diff_sigma1_sigma3": c["max_rel_diff"],
            "first_step_above_tol": "none" if first is None else int(longer["step"][first]),
            "axial_strain_at_first": (float("nan") if first is None
                                      else float(longer["axial_strain"][first])),
            "newton_equal": c["newton_equal"], "cut_backs_equal": c["cuts_equal"],
            "agree": first is None and c["newton_equal"] and c["cuts_equal"]
            and ra["ok"] and rb["ok"]}


def run_row(label, r):
    s = r["summary"] or {}
    return {"run": label, "ranks": r["ranks"], "ok": r["ok"], "started_s": r["started_s"],
            "wall_time_s": r["wall_time_s"], "load_at_start": r["load_at_start"],
            "steps": s.get("steps", ""), "newton_iterations_total":
            s.get("newton_iterations_total", ""), "cut_backs": s.get("cut_backs", ""),
            "residual_sigma1_sigma3": _num(s.get("residual_sigma1_sigma3")),
            "band_width_mm": 1e3 * _num(s.get("band_width_m")),
            "band_angle_deg": _num(s.get("band_angle_deg")), "reason": r["reason"]}


def overlap(rows):
    """Seconds during which the first two runs (the pair) ran side by side."""
    (a, b) = rows[:2]
    end = min(a["started_s"] + a["wall_time_s"], b["started_s"] + b["wall_time_s"])
    return max(0.0, end - max(a["started_s"], b["started_s"]))


def verdict_line(rows, pairs):
    """One sentence: ONE PATH, NOT ONE PATH (where each pair parts) or the failed runs."""
    failed = [r for r in rows if not r["ok"]]
    if failed:
        return ("run(s) " + ", ".join(f"{r['run']} FAILED ({r['reason']})" for r in failed)
                + "; see their run.log")
    apart = [p for p in pairs if not p["agree"]]
    if not apart:
        largest = max(p["max_rel_diff_sigma1_sigma3"] for p in pairs)
        return (f"ONE PATH: the three runs agree to {TOL:g} in sigma1/sigma3 over all "
                f"{pairs[0]['rows_a']} rows (largest difference {largest:.2g}), with the same "
                "Newton counts and cut-backs")
    return "NOT ONE PATH: " + "; ".join(
        f"{p['run_a']} and {p['run_b']} part at step {p['first_step_above_tol']} "
        f"(axial strain {100 * p['axial_strain_at_first']:.3g} %, largest difference "
        f"{p['max_rel_diff_sigma1_sigma3']:.2g}, Newton counts "
        f"{'equal' if p['newton_equal'] else 'differ'}, cut-backs "
        f"{'equal' if p['cut_backs_equal'] else 'differ'})" for p in apart)


def report(scene, mesh_size, rows, pairs, verdict):
    h = "the scene's mesh" if mesh_size is None else f"h = {mesh_size:g} mm"
    return "\n".join([
        f"# One path: scene {scene}, {h}\n",
        f"**{verdict}.**\n",
        f"Tolerance {TOL:g} on |Δ σ1/σ3| / max |σ1/σ3|, row by row over the whole history.\n",
        "## Runs\n", markdown(rows, list(RUN_COLUMNS)),
        f"The pair ran side by side for {overlap(rows):.0f} s of its {rows[0]['wall_time_s']:.0f} "
        f"and {rows[1]['wall_time_s']:.0f} s (load_at_start: the 1-minute load average when the "
        "run started; wall times are indicative).\n",
        "## Pairs\n", markdown(pairs, list(PAIR_COLUMNS))])


def _num(v):
    return float("nan") if v is None else float(v)


def _fmt(v):
    return f"{v:.3g}" if isinstance(v, float) else str(v)
