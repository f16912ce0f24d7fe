"""PETSc options pass through (dict, command-line style, global database) per problem prefix;
apex points get the documented Jacobian-only stiffness."""
import warnings

import numpy as np
import pytest
from petsc4py import PETSc

from fenics_granular.errors import OptionWarning
from fenics_granular.fem import petsc_options
from fenics_granular.fem.constitutive import IN_PLANE
from fenics_granular.material.return_map import APEX
from fenics_granular.material.tensors import elastic_matrix

from compression import build, sand

pytestmark = pytest.mark.dolfinx


def test_options_from_argv():
    got = petsc_options.options_from_argv(["-snes_type", "newtonls", "-snes_monitor",
                                           "-ksp_rtol", "1e-9", "-mg_levels_ksp_chebyshev_esteig",
                                           "0,0.2,0,1.3", "-x", "-1.5"])
    assert got == {"snes_type": "newtonls", "snes_monitor": "", "ksp_rtol": "1e-9",
                   "mg_levels_ksp_chebyshev_esteig": "0,0.2,0,1.3", "x": "-1.5"}


def test_options_reach_each_problem_only():
    db = PETSc.Options()
    db["snes_max_it"] = 7                       # as if given on the command line
    try:
        _, a, _ = build(sand(), h=40e-3, petsc_options={"ksp_type": "gmres", "pc_type": "gamg"})
        _, b, _ = build(sand(), h=40e-3)
    finally:
        db.delValue("snes_max_it")
    assert a.snes.getTolerances()[3] == b.snes.getTolerances()[3] == 7
    assert (a.snes.getKSP().getType(), a.snes.getKSP().getPC().getType()) == ("gmres", "gamg")
    esteig = "mg_levels_ksp_chebyshev_esteig"
    assert a.options[esteig] == petsc_options.GAMG_DEFAULTS[esteig]
    assert (b.snes.getKSP().getType(), b.snes.getKSP().getPC().getType()) == ("preonly", "lu")
    assert b.snes.getKSP().getPC().getFactorSolverType() == "mumps"
    assert b.snes.getTolerances()[0] == pytest.approx(1e-10)
    # under their own prefixes, the entries PETSc reads only at set-up (GAMG's levels here)
    # stay in the global database until the first solve, the others go at once (the database
    # holds 512 entries in PETSc 3.18)
    prefixes = (a.snes.getOptionsPrefix(), b.snes.getOptionsPrefix())
    assert prefixes[0] != prefixes[1]
    mine = {k for k in db.getAll() if k.startswith(prefixes)}
    assert mine == {prefixes[0] + "mg_levels_ksp_chebyshev_esteig"}


def test_options_read_at_the_first_factorisation_reach_it(tmp_path):
    """A MUMPS control (ICNTL(14), the workspace increase in %) reaches the factorisation made
    at the first solve (it did not: the options were taken out of the database after
    setFromOptions, so every mat_mumps_ option was silently ignored), and so do the options of
    a preconditioner's inner solver (telescope_: MUMPS on one rank)."""
    sample, problem, platens = build(sand(), h=40e-3, petsc_options={"mat_mumps_icntl_14": 55})
    platens.top.value = -1e-4
    assert problem.solve(0.1).converged
    factor = problem.linear_solver.getPC().getFactorMatrix()
    assert factor.getMumpsIcntl(14) == 55
    # and then they leave the database (at most 512 entries in PETSc 3.18: a session of many
    # problems filled it, "Number of options 512 < max number of options 512")
    prefix = problem.snes.getOptionsPrefix()
    assert not [k for k in PETSc.Options().getAll() if k.startswith(prefix)]
    sample, problem, platens = build(sand(), h=40e-3, petsc_options={
        "pc_type": "telescope", "pc_telescope_reduction_factor": 1, "telescope_pc_type": "lu",
        "telescope_pc_factor_mat_solver_type": "mumps"})
    platens.top.value = -1e-4
    assert problem.solve(0.1).converged
    view = tmp_path / "ksp.txt"          # petsc4py 3.18 has no getter for telescope's inner KSP
    viewer = PETSc.Viewer().createASCII(str(view), comm=problem.comm)
    problem.linear_solver.view(viewer)
    viewer.destroy()
    inner = view.read_text().split("telescope_) 1 MPI process", 2)[-1]
    assert "type: lu" in inner and "package used to perform factorization: mumps" in inner


def test_a_nonlinear_preconditioner_gets_its_own_options():
    """npc_ options (here from the global database, as `-npc_...` on the command line) reach the
    nonlinear preconditioner of the problem's SNES, its KSP included, and a near miss among
    them is named like any other."""
    db = PETSc.Options()
    db["npc_snes_max_it"] = 1
    try:
        with pytest.warns(OptionWarning,
                          match="'npc_snes_linesarch_type'.*'npc_snes_linesearch_type'"):
            _, problem, _ = build(sand(), h=40e-3, check_options=True, petsc_options={
                "snes_type": "ngmres", "npc_snes_type": "newtonls", "npc_ksp_type": "preonly",
                "npc_pc_type": "lu", "npc_snes_linesarch_type": "bt"})
    finally:
        db.delValue("npc_snes_max_it")
    npc = problem.snes.getNPC()
    assert (problem.snes.getType(), npc.getType()) == ("ngmres", "newtonls")
    assert npc.getTolerances()[3] == 1
    assert (npc.getKSP().getType(), npc.getKSP().getPC().getType()) == ("preonly", "lu")


def test_a_misspelled_option_is_named_with_the_one_meant():
    """PETSc ignores an option it does not know; a problem that asks for the check
    (check_options=True) names it next to the option PETSc read under a close name — and stays
    silent about correct names, about options the chosen types ignore (ksp_rtol with preonly),
    options read at solve time (snes_view) and mat_ options (read at the factorisation)."""
    misspelled = {"snes_linesarch_type": "bt", "snes_maxit": 3}
    with pytest.warns(OptionWarning) as record:
        _, problem, _ = build(sand(), h=40e-3, check_options=True, petsc_options=misspelled)
    text = " ".join(str(w.message) for w in record)
    assert "'snes_linesarch_type'" in text and "'snes_linesearch_type'" in text
    assert "'snes_maxit'" in text and "'snes_max_it'" in text
    assert problem.snes.getTolerances()[3] == 25                 # ignored indeed, as PETSc does
    with warnings.catch_warnings():
        warnings.simplefilter("error", OptionWarning)
        _, problem, _ = build(sand(), h=40e-3, check_options=True, petsc_options={
            "snes_linesearch_type": "bt", "snes_max_it": 3, "ksp_rtol": 1e-3, "snes_view": "",
            "mat_mumps_icntl_14": 50})
    assert problem.snes.getTolerances()[3] == 3


def test_the_spell_check_is_opt_in(capfd):
    """Without check_options the problem runs setFromOptions as it is: no warning, no -help
    capture, and the misspelled option ignored all the same."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", OptionWarning)
        _, problem, _ = build(sand(), h=40e-3, petsc_options={"snes_maxit": 3})
    assert problem.snes.getTolerances()[3] == 25
    assert "snes_linesearch_type" not in capfd.readouterr().out


def test_a_users_own_help_is_printed_not_swallowed(capfd):
    """With -help in the options database the user wants PETSc's help text: the problem leaves
    it on the terminal and does no check of its own."""
    db = PETSc.Options()
    db["help"] = ""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", OptionWarning)
            build(sand(), h=40e-3, check_options=True,
                  petsc_options={"snes_linesarch_type": "bt"})
    finally:
        db.delValue("help")
    assert "snes_linesearch_type" in capfd.readouterr().out


def test_apex_stiffness_in_jacobian_only():
    mat = sand()
    _, problem, _ = build(mat, h=40e-3, apex_stiffness=1e-6)
    n = problem.rule.size
    strain = np.zeros((n, 4))
    strain[:, :2] = 0.05                          # strong dilation: every point at the apex
    trial = problem.points.evaluate(strain, 1.0)
    assert (trial.merged.regime == APEX).all()
    problem.points.write_stress(trial, problem.sigma)
    problem.points.write_tangent(trial, problem.tangent, problem.apex_stiffness)
    C = elastic_matrix(mat.K, mat.G, 4)[np.ix_(IN_PLANE, IN_PLANE)]
    tan = problem.tangent.x.array[: 9 * n].reshape(n, 3, 3)
    assert np.allclose(tan, 1e-6 * C, rtol=1e-14, atol=0)
    assert np.all(problem.sigma.x.array[: 3 * n] == 0.0)    # the residual sees σ = 0 exactly
