"""`study experiment`: calibrate what §4.2 does not give — the test's time scale against ε̇s*
and the dilation table's peak strain — by a few runs of the plane-strain scene on one coarse
mesh (4 mm by default).  Writes DIR/experiment.csv, experiment.md and keeps the runs in DIR/runs/.

Inputs: the default scene (`plane_strain.toml`: E, ν, μ̄l, μ̄u, ε̇s* of the paper, the corner
disc) and the idealized Fig 13 table of `scenes.plane_strain.dilation` with its peak angle and
decay fixed; unknowns: `pseudo_duration` T (the test lasts T units of the time in which
ε̇s* = 1) and the table's `eps_peak`.  Targets (issue 15, with half the tolerances as margin
for the finer meshes): before the band the rate-dependent curve follows the rate-independent
one (peaks within GAP_MAX) and μ̄ outside the band stays within MU_OUT_MAX of μ̄l; the band
localizes at εa = 3 %.

1. time scale: the rate-independent reference (its vanishing viscosity η scales with T, so it
   does not depend on T) and the rate-dependent model at every T of TIMES; the chosen T is the
   shortest test that meets both targets — the shortest, because it keeps the largest rate
   effect in the band after localization (the paper's "slight increase in strength");
2. peak strain: at that T, localization strain against eps_peak by secant steps from
   EPS_PEAK_START (the earlier idealization) to the 3 % target, within TOLERANCE;
3. check: both models at the chosen values, the targets printed with the measured values.
"""
from __future__ import annotations

from ..scenes.config import load_scene
from ..scenes.plane_strain.dilation import write_table
from ..tables import markdown, write_csv
from .runs import run_plane_strain, scene_variant

FIT_MESH_MM = 4.0
TIMES = (1.0, 5.0, 10.0, 20.0, 40.0)   # pseudo_duration candidates; 1 = the earlier pseudo-time
EPS_PEAK_START = 0.015                   # the earlier table's peak strain
# fixed: peak at the plane-strain bound, slow decay (CSV header)
PSI_PEAK_DEG, EPS_DECAY = 9.5, 0.1
ETA_PER_TIME = 0.0025                    # rate-independent η per unit of T (the earlier η at T = 1)
TARGET_LOCALIZATION = 0.03               # the experiment's "about 3 %"
# of the localization strain: two nominal steps (0.05 % each)
TOLERANCE = 0.001
MAX_ITERATIONS = 5                       # secant runs on eps_peak
GAP_MAX = 0.01                           # |peak RD / peak RI - 1|, half of issue 15's 2 %
MU_OUT_MAX = 0.005                       # max μ̄ outside the band - μ̄l, half of its 0.01
COLUMNS = ("stage", "model", "pseudo_duration", "eps_peak", "ok", "peak_sigma1_sigma3", "peak_gap",
           "mu_out_rise", "mu_in_rise_final", "localization_axial_strain",
           "band_angle_at_onset_deg",
           "band_angle_at_onset_ridge_deg", "acoustic_band_angle_deg", "band_angle_deg",
           "dominant_share", "residual_sigma1_sigma3", "wall_time_s")


def run(args):
    fit = Fit(args.out, args.mesh_size or FIT_MESH_MM, args.ranks)
    times = TIMES[:2] if args.quick else TIMES
    ri = fit.case("time", "rate-independent", 1.0, EPS_PEAK_START)
    rows = [ri] + [fit.case("time", "rate-dependent", t, EPS_PEAK_START, ri) for t in times]
    t_star = choose_time(rows[1:])
    print(f"experiment: time scale T = {t_star:g} (shortest test with peak gap <= {GAP_MAX:g} and "
          f"mu_bar outside - mu_l <= {MU_OUT_MAX:g})", flush=True)
    first = next(r for r in rows[1:] if r["pseudo_duration"] == t_star)
    tried, eps_star = fit_peak_strain(fit, first, ri)
    print(f"experiment: eps_peak = {eps_star:g} (localization at {100 * TARGET_LOCALIZATION:g} %)",
          flush=True)
    ri_check = fit.case("check", "rate-independent", t_star, eps_star)
    rows += tried + [ri_check, fit.case("check", "rate-dependent", t_star, eps_star, ri_check)]
    chosen = {"pseudo_duration": t_star, "regularization_eta": ETA_PER_TIME * t_star,
              "eps_peak": eps_star, "psi_peak_deg": PSI_PEAK_DEG, "eps_decay": EPS_DECAY}
    report(args.out, rows, chosen)
    return 0 if all(r["ok"] for r in rows) else 1


class Fit:
    """The fit's runs: scene variants (T, eps_peak) of the default scene in DIR/runs/."""

    def __init__(self, out, mesh_mm, ranks):
        self.out, self.mesh, self.ranks = out, mesh_mm, ranks
        self.mu_l = load_scene("plane_strain")[1].mu_l

    def scene(self, duration, eps_peak):
        """The default scene with pseudo_duration, η = ETA_PER_TIME·T and a table at eps_peak."""
        folder = self.out / "scenes"
        folder.mkdir(parents=True, exist_ok=True)
        table = write_table(folder / f"dilation_eps{eps_peak:g}.csv", PSI_PEAK_DEG, eps_peak,
                            EPS_DECAY)
        return scene_variant(folder / f"T{duration:g}_eps{eps_peak:g}.toml",
                             material={"dilatancy": {"law": "table", "file": str(table),
                                                     "psi_mapping": "tan"}},
                             loading={"pseudo_duration": duration},
                             solver={"regularization_eta": ETA_PER_TIME * duration})

    def case(self, stage, model, duration, eps_peak, reference=None):
        """One run as a row of the fit's table; `reference`: the rate-independent row its peak
        is compared with."""
        name = f"{model}_T{duration:g}_eps{eps_peak:g}_h{self.mesh:g}"
        res = run_plane_strain(self.out / "runs" / name, scene=self.scene(duration, eps_peak),
                               mesh_size=self.mesh, model=model, ranks=self.ranks)
        r = measure(res, model, self.mu_l)
        r.update(stage=stage, pseudo_duration=duration, eps_peak=eps_peak)
        if reference is not None and reference["ok"] and r["ok"]:
            r["peak_gap"] = r["peak_sigma1_sigma3"] / reference["peak_sigma1_sigma3"] - 1.0
        print("experiment: " + "  ".join(f"{k} {_fmt(r[k])}" for k in COLUMNS), flush=True)
        return r


def measure(res, model, mu_l):
    """The fit's numbers of one `run_plane_strain` result (μ̄ rises above `mu_l`)."""
    nan = float("nan")
    r = {k: nan for k in COLUMNS}
    r.update(model=model, ok=res["ok"], wall_time_s=res["wall_time_s"])
    if not res["ok"]:
        return r
    s, h = res["summary"], res["history"]
    loc = s["localization_axial_strain"]
    segs = s["band_segments"]
    r.update(peak_sigma1_sigma3=s["peak_sigma1_sigma3"],
             residual_sigma1_sigma3=s["residual_sigma1_sigma3"],
             mu_out_rise=float(_finite_max(h["mu_bar_out_band"]) - mu_l),
             mu_in_rise_final=s["mu_bar_in_band_final"] - mu_l,
             localization_axial_strain=loc if loc else nan,
             band_angle_at_onset_deg=_num(s["band_angle_at_onset_deg"]),
             band_angle_at_onset_ridge_deg=_num(s.get("band_angle_at_onset_ridge_deg")),
             acoustic_band_angle_deg=_num(s["acoustic_band_angle_deg"]),
             band_angle_deg=_num(s["band_angle_deg"]),
             dominant_share=segs[0]["weight_fraction"] if segs else nan)
    return r


def choose_time(rows):
    """The shortest test duration whose rate-dependent run meets both targets (the longest
    tried when none does)."""
    good = [r["pseudo_duration"] for r in rows
            if r["ok"] and abs(r["peak_gap"]) <= GAP_MAX and r["mu_out_rise"] <= MU_OUT_MAX]
    return min(good) if good else max(r["pseudo_duration"] for r in rows)


def fit_peak_strain(fit, first, reference):
    """Secant iterations on eps_peak (kept to a bracket once the target is bracketed) from the
    run `first` at EPS_PEAK_START until the localization strain is within TOLERANCE of the
    target; the first step scales eps_peak by target/localization.  Returns (the runs tried,
    the eps_peak of the run closest to the target)."""
    points, tried = [first], []
    guess = round(first["eps_peak"] * TARGET_LOCALIZATION / first["localization_axial_strain"], 4)
    for _ in range(MAX_ITERATIONS):
        if any(r["eps_peak"] == guess for r in points):
            break
        row = fit.case("peak strain", "rate-dependent", first["pseudo_duration"], guess, reference)
        points.append(row)
        tried.append(row)
        if (not row["ok"]
                or abs(row["localization_axial_strain"] - TARGET_LOCALIZATION) <= TOLERANCE):
            break
        guess = secant(points)
    best = min((r for r in points if r["ok"]),
               key=lambda r: abs(r["localization_axial_strain"] - TARGET_LOCALIZATION))
    return tried, best["eps_peak"]


def secant(points):
    """The next eps_peak: linear in localization strain through the nearest points on either
    side of the target (the last two while it is not bracketed), rounded to the table's 4
    decimals."""
    miss = [(r["localization_axial_strain"] - TARGET_LOCALIZATION, r["eps_peak"]) for r in points
            if r["ok"]]
    below = [m for m in miss if m[0] < 0]
    above = [m for m in miss if m[0] > 0]
    (y0, x0), (y1, x1) = (max(below), min(above)) if below and above else miss[-2:]
    if y1 == y0:
        return x1
    return round(x0 - y0 * (x1 - x0) / (y1 - y0), 4)


def report(out, rows, chosen):
    write_csv(out / "experiment.csv", {c: [r[c] for r in rows] for c in COLUMNS})
    text = ["# Calibration of the plane-strain experiment (§4.2)\n", markdown(rows, list(COLUMNS)),
            "\nChosen (write into plane_strain.toml / dilation_mooney.csv):\n"]
    text += [f"- {k} = {v:g}" for k, v in chosen.items()]
    (out / "experiment.md").write_text("\n".join(text) + "\n")
    for k, v in chosen.items():
        print(f"experiment: chosen {k} = {v:g}")


def _finite_max(a):
    a = a[a == a]
    return a.max() if len(a) else float("nan")


def _num(v):
    return float("nan") if v is None else float(v)


def _fmt(v):
    return f"{v:.4g}" if isinstance(v, float) else str(v)
