"""Do the tests fail when the physics is wrong?  Plant one physics error at a time in a copy
of the tree and run the tests that should catch it; print which errors survived.

    /usr/bin/python3 scripts/mutation_check.py [--only SUBSTRING] [--list]

Each mutant is one exact text replacement in one file (the script refuses a mutant whose text
is not found exactly once, so an edit of the source shows up here) and the test paths expected
to kill it.  A mutant is killed when pytest fails (-x: the first failure ends it); it survives
when every selected test passes — a gap in the suite.  The copy lives in a temporary folder;
the working tree is never touched.  Takes a few minutes (one pytest run per mutant).
"""
from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MAT, FEM, ANA = "fenics_granular/material/", "fenics_granular/fem/", "fenics_granular/analysis/"
T_MAT, T_FEM, T_ANA = "tests/material", "tests/fem", "tests/analysis"
T_PATCH = "tests/fem/test_patch.py"

# (label, file, text, replacement, tests)
MUTANTS = [
    ("dilatancy sign in the cone's p update", MAT + "return_map.py",
     "p = p_tr - K * b * dl\n        r = q_tr", "p = p_tr + K * b * dl\n        r = q_tr", [T_MAT]),
    ("dilatancy sign in the returned stress", MAT + "return_map.py",
     "p = p_tr - step.K * b * dl\n    for i", "p = p_tr + step.K * b * dl\n    for i", [T_MAT]),
    ("2G instead of 3G in q = qtr - 3GΔλ", MAT + "return_map.py",
     "r = q_tr - 3.0 * G * dl + mu * p", "r = q_tr - 2.0 * G * dl + mu * p", [T_MAT]),
    ("yield test without the rate term", MAT + "return_map.py",
     "f_tr = q_tr + (beta + mu_bar) * p_tr", "f_tr = q_tr + beta * p_tr", [T_MAT]),
    ("plastic volume change without β", MAT + "return_map.py",
     "upd.eps_v[sl][cone] += b * dl", "upd.eps_v[sl][cone] += dl", [T_MAT]),
    ("rate = Δλ, not Δλ/Δt", MAT + "return_map.py",
     "upd.rate[sl][cone] = dl / step.dt", "upd.rate[sl][cone] = dl", [T_MAT]),
    ("consistency derivative without β'Δλ", MAT + "return_map.py",
     "- mu * K * (b + db * dl)", "- mu * K * b", [T_MAT]),
    ("cone tangent: d = 2G instead of 2G(1 − a)", MAT + "return_map.py",
     "d = 2.0 * G * (1.0 - a)", "d = 2.0 * G", [T_MAT]),
    ("cone tangent: γ and δ swapped (tangent transposed)", MAT + "return_map.py",
     "y = (SQRT6 * G / dr * kb) * n", "y = (SQRT6 * G / dr * K * mu) * n", [T_MAT]),
    ("apex: plastic volume change p/3K instead of p/K", MAT + "return_map.py",
     "upd.eps_v[sl][apex] += p_tr[apex] / step.K", "upd.eps_v[sl][apex] += p_tr[apex] / (3 * step.K)",
     [T_MAT]),
    ("apex: εs not advanced", MAT + "return_map.py",
     "    eps_s[apex] += dl\n", "    eps_s[apex] += 0.0 * dl\n", [T_MAT]),
    ("elastic matrix with G instead of 2G", MAT + "tensors.py",
     "return K * np.outer(one, one) + 2.0 * G * dev_projector(ncomp)",
     "return K * np.outer(one, one) + G * dev_projector(ncomp)", [T_MAT]),
    ("q = √3‖dev σ‖ instead of √(3/2)", MAT + "tensors.py",
     "SQRT32 = np.sqrt(1.5)", "SQRT32 = np.sqrt(3.0)", [T_MAT]),
    ("Eq 2.10 with ε̇s* in the numerator", MAT + "laws.py",
     "return self.mu_l + jump * r / d, jump * self.rate_star / (d * d)",
     "return self.mu_l + jump * self.rate_star / d, jump * self.rate_star / (d * d)", [T_MAT]),
    ("Eq 2.10 derivative off by a factor 2", MAT + "laws.py",
     "return self.mu_l + jump * r / d, jump * self.rate_star / (d * d)",
     "return self.mu_l + jump * r / d, 2 * jump * self.rate_star / (d * d)", [T_MAT]),
    ("Eq 2.9 peak at εs*/2", MAT + "laws.py",
     "x = np.asarray(eps_s, dtype=float) / self.eps_star", "x = 2 * np.asarray(eps_s, dtype=float) / self.eps_star",
     [T_MAT]),
    ("Eq 2.9 derivative sign", MAT + "laws.py",
     "(self.beta_star / self.eps_star) * rest * e", "-(self.beta_star / self.eps_star) * rest * e", [T_MAT]),
    ("table slope zero (β' dropped)", MAT + "laws.py",
     "return value, np.where(inside, slope[k], 0.0)", "return value, np.where(inside, 0.0 * slope[k], 0.0)",
     [T_MAT]),
    ("ψ → β by sin instead of tan", MAT + "laws.py",
     "        return np.tan(psi)\n", "        return np.sin(psi)\n", [T_MAT, "tests/scenes"]),
    ("plane-strain bound without the β terms", MAT + "laws.py",
     "np.sqrt(1.0 - beta**2 / 9.0) / (1.0 - mu * beta / 9.0)", "1.0", [T_MAT]),
    ("Mandel strain: γxy instead of √2 εxy", FEM + "equations.py",
     "SQRT2 * e[0, 1]])", "2.0 * e[0, 1]])", [T_PATCH]),
    ("Jacobian built from the transposed tangent", FEM + "constitutive.py",
     "tan[sel, i, j] = T[:, a, b]", "tan[sel, i, j] = T[:, b, a]", [T_FEM]),
    ("tractions with the wrong sign", FEM + "equations.py",
     "internal if external is None else internal - external", "internal if external is None else internal + external",
     [T_PATCH]),
    ("IMPL-EX tangent without the n̂⊗n̂ term", MAT + "implex.py",
     "soft = dev[None] - nhat[:, :, None] * nhat[:, None, :]", "soft = dev[None]",
     [T_MAT]),
    ("IMPL-EX extrapolation not scaled by the loading", MAT + "implex.py",
     "dl = state.rate * dt * self.scale", "dl = state.rate * dt", [T_MAT]),
    ("the problem does not tell the laws the data ratio", FEM + "problem.py",
     "        self.points.follow_loading(s, self.dt, self._dt_last)\n", "", ["tests/fem/test_limit_loads.py"]),
    ("band: μ̄ in and out of the band swapped", ANA + "band.py",
     "avg(mu_bar, mask), avg(mu_bar, out)", "avg(mu_bar, out), avg(mu_bar, mask)", [T_ANA, "tests/scenes"]),
    ("nucleation: the ridge fit without the background model", ANA + "nucleation.py",
     "return v - (v @ q) @ q.T", "return v", [T_ANA]),
    ("nucleation: the ridge's quadrant not flipped", ANA + "nucleation.py",
     "d[sel] * flip", "d[sel]", [T_ANA]),
    ("slope: μ̄ − μ̄l without β", "fenics_granular/scenes/slope/solver.py",
     "np.abs(tau) / sn - beta - law.mu_l", "np.abs(tau) / sn - law.mu_l", ["tests/scenes/slope"]),
    ("Rudnicki–Rice angle 45° + arcsin α (no ½)", ANA + "acoustic.py",
     "theta = 45.0 + 0.5 * np.degrees(np.arcsin(alpha))", "theta = 45.0 + np.degrees(np.arcsin(alpha))",
     [T_ANA]),
    ("Rudnicki–Rice critical hardening without the (β − μ)² term", ANA + "acoustic.py",
     "h_crit = ((1.0 + nu) / (9.0 * (1.0 - nu)) * (beta_r - mu_r) ** 2", "h_crit = (0.0", [T_ANA]),
    ("Rudnicki–Rice hardening modulus without the 1/3", ANA + "acoustic.py",
     "return -np.asarray(p) * np.asarray(dmu_deps_s) / 3.0", "return -np.asarray(p) * np.asarray(dmu_deps_s)",
     [T_ANA]),
    ("scene: σ1/σ3 as σr/σa", "fenics_granular/scenes/plane_strain/measures.py",
     '"sigma1_sigma3": sa / sr}', '"sigma1_sigma3": sr / sa}', ["tests/scenes/plane_strain"]),
    ("acoustic tensor with the normal's components swapped", ANA + "acoustic.py",
     "np.stack([np.cos(phi), np.sin(phi)], axis=-1)", "np.stack([np.sin(phi), np.cos(phi)], axis=-1)",
     [T_ANA, T_MAT]),
]


def run(mutant, tree):
    label, rel, old, new, tests = mutant
    path = Path(tree, rel)
    text = path.read_text()
    if text.count(old) != 1:
        return label, "NOT FOUND", 0.0, ""
    path.write_text(text.replace(old, new))
    t = time.perf_counter()
    try:
        cmd = [sys.executable, "-m", "pytest", "-x", "-q", "-rfE", "-p", "no:cacheprovider", *tests]
        proc = subprocess.run(cmd, cwd=tree, capture_output=True, text=True, timeout=1800)
        verdict = "killed" if proc.returncode == 1 else "SURVIVED" if proc.returncode == 0 else "ERROR"
        by = next((line for line in proc.stdout.splitlines() if line.startswith(("FAILED", "ERROR"))), "")
    except subprocess.TimeoutExpired:
        verdict, by = "killed (timeout)", ""
    finally:
        path.write_text(text)
    return label, verdict, time.perf_counter() - t, by


def copy_tree(tree):
    """The project's folders and top-level files into `tree` (a failing test must fail on the
    mutant, not on a missing file): not the whole checkout, whose .chroot/ (the Debian 13 root,
    with its bind mounts) and run outputs would fill the disk."""
    skip = shutil.ignore_patterns("__pycache__", "*.pyc", ".pytest_cache", "_build")
    for name in ("fenics_granular", "tests", "meshes", "demos", "scripts", "docs", "docker"):
        shutil.copytree(ROOT / name, tree / name, ignore=skip)
    for name in ("pyproject.toml", "Makefile", "README.md"):
        shutil.copy2(ROOT / name, tree / name)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--only", help="run the mutants whose label contains this text")
    ap.add_argument("--skip", action="append", default=[], help="leave out the mutants whose label "
                    "contains this text (repeatable)")
    ap.add_argument("--list", action="store_true", help="list the mutants and exit")
    args = ap.parse_args(argv)
    chosen = [m for m in MUTANTS if (args.only is None or args.only in m[0])
              and not any(s in m[0] for s in args.skip)]
    if args.list:
        for m in chosen:
            print(f"{m[0]}  ({m[1]}; tests {' '.join(m[4])})")
        return 0
    with tempfile.TemporaryDirectory(prefix="mutants-") as tmp:
        tree = Path(tmp, "tree")
        copy_tree(tree)
        results = [run(m, tree) for m in chosen]
        for label, verdict, secs, by in results:
            print(f"{verdict:17s} {secs:7.1f} s  {label}", flush=True)
            if by:
                print(f"{'':27s}{by[:150]}")
    survived = [r for r in results if not r[1].startswith("killed")]
    print(f"{len(results) - len(survived)} of {len(results)} mutants killed")
    return 1 if survived else 0


if __name__ == "__main__":
    sys.exit(main())
