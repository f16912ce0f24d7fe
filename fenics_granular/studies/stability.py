"""`study stability`: the matrix of stiff and extreme cases (DIR/stability.csv, .md, .png).

Material-point cases run here; finite-element cases (small meshes) come from
`stability_fem` when dolfinx is importable.  Every case ends converged with its check, or in a
named error (its `reason`); NaN/Inf is scanned for in every returned array."""
from __future__ import annotations

from .. import plots
from ..tables import markdown, write_csv
from .cases import COLUMNS, run_case
from .stability_points import material_point_cases


def all_cases(quick=False):
    cases = material_point_cases()
    try:
        from .stability_fem import fem_cases
    except ImportError as exc:  # no dolfinx on this machine: material-point cases only
        print(f"stability: finite-element cases skipped ({exc})")
        return cases
    return cases + fem_cases(quick)


def run(args):
    rows = []
    for name, kind, fn, expect in all_cases(args.quick):
        row = run_case(name, kind, fn, expect)
        rows.append(row)
        flag = "ok " if row["check_passed"] else "BAD"
        print(f"{flag} {name:45s} converged={row['converged']!s:5} newton "
              f"{row['newton_mean']:.2f}/{row['newton_max']} cutbacks {row['cutbacks']} "
              f"{row['wall_time_s']:.2f}s  {row['check']}"
              + (f"  [{row['reason']}]" if row["reason"] else ""), flush=True)
    write_csv(args.out / "stability.csv", {c: [r[c] for r in rows] for c in COLUMNS})
    (args.out / "stability.md").write_text(markdown(rows, list(COLUMNS)))
    figure(rows, args.out / "stability.png")
    bad = [r["case"] for r in rows if not r["check_passed"] or r["nan_seen"]]
    print(f"stability: {len(rows)} cases, {sum(r['nan_seen'] for r in rows)} with NaN/Inf, "
          f"{len(bad)} failing their check{': ' + ', '.join(bad) if bad else ''}")
    return 1 if bad else 0


def figure(rows, path):
    plt = plots.pyplot()
    fig, ax = plt.subplots(figsize=(9, 0.28 * len(rows) + 1.2))
    y = range(len(rows))
    colours = ["tab:green" if r["check_passed"] else "tab:red" for r in rows]
    ax.barh(y, [r["newton_mean"] for r in rows], color=colours)
    ax.scatter([r["newton_max"] for r in rows], y, marker="|", c="k", s=80, label="max")
    ax.set_yticks(list(y), [r["case"] for r in rows], fontsize=7)
    ax.invert_yaxis()
    ax.set(xlabel="Newton iterations per step (bar: mean, tick: max); green = check passed")
    ax.legend(loc="lower right")
    plots.save(fig, path)
