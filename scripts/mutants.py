"""The physics errors that scripts/mutation_check.py plants, one at a time, and the tests named
to catch each.  A mutant is one exact text replacement in one file (the check refuses a mutant
whose text is not found exactly once, so an edit of the source shows up as NOT FOUND).

Killers are pytest node ids or files.  FIXTURE pins the return map's own earlier output to
1e-12: it catches nearly any change there, so a kill by it alone shows no physics test caught
the error; it is listed last and run only when the physics killers all pass.  `bench`: a
mutant whose killer reruns a scene or the fine limit-load meshes (1–2 min each with its
control run), run only with --bench, not in the suite.
"""
from __future__ import annotations

from dataclasses import dataclass

FIXTURE = "tests/material/test_return_map_fixture.py"
MAT, FEM, ANA = "fenics_granular/material/", "fenics_granular/fem/", "fenics_granular/analysis/"
RM, EVOLUTION = MAT + "return_map.py", MAT + "evolution.py"
ACOUSTIC, BAND = ANA + "acoustic.py", ANA + "band.py"
LIMIT_PY = "fenics_granular/studies/limit_loads.py"
FIT = "fenics_granular/scenes/calibration/fit.py"
# the physics tests the material mutants are named for
T_RM = "tests/material/test_return_map.py"
YIELD = T_RM + "::test_cone_points_satisfy_yield_and_flow_rule"
QUADRATIC = T_RM + "::test_local_newton_converges_quadratically_below_1e12"
APEX = T_RM + "::test_apex_returns_zero_stress_without_nan"
FD = "tests/material/test_tangent.py::test_tangent_matches_central_differences"
T_TRI = "tests/material/test_triaxial.py"
PS_LIMIT = T_TRI + "::test_plane_strain_limit_state_matches_the_closed_form"
PARAMS = "tests/material/test_params.py"
TABLES = "tests/material/test_dilatancy_tables.py"
IMPLEX = "tests/material/test_implex.py"
T_ACOUSTIC, T_BAND = "tests/analysis/test_acoustic.py", "tests/analysis/test_band.py"
RR = T_ACOUSTIC + "::test_onset_and_angle_match_rudnicki_rice"
PATCH = "tests/fem/test_patch.py"
LIMIT = "tests/fem/test_limit_loads.py"
CAVITY = LIMIT + "::test_collapse_plateau_matches_the_closed_form[cavity-1000.0]"
WALL = LIMIT + "::test_collapse_plateau_matches_the_closed_form[active_wall-1000.0]"
CALIBRATE = "tests/scenes/calibration/test_calibrate.py"
T_NUC = "tests/analysis/test_nucleation.py"
T_STEP = "tests/stepping/test_stepping.py"
T_NEWTON = "tests/fem/test_newton.py"
T_PRED = "tests/fem/test_predictor.py"
T_CONTROL = "tests/fem/test_control.py"
T_CHECKPOINT = "tests/fem/test_checkpoint.py"
T_MESH = "tests/fem/test_mesh_output.py"
T_INPUTS = "tests/fem/test_inputs.py"
PS_SETUP = "tests/scenes/plane_strain/test_plane_strain_setup.py"
PS_SCENE = "tests/scenes/plane_strain/test_plane_strain_scene.py"
T_SLOPE = "tests/scenes/slope/test_slope.py"


@dataclass(frozen=True)
class Mutant:
    label: str
    file: str
    old: str
    new: str
    killers: tuple
    bench: bool = False


def m(label, file, old, new, *killers, bench=False):
    return Mutant(label, file, old, new, tuple(killers), bench)


RETURN_MAP = [
    m("dilatancy sign in the cone's p update", RM,
      "p = p_tr - K * b * dl\n        r = q_tr", "p = p_tr + K * b * dl\n        r = q_tr",
      YIELD, PS_LIMIT, FIXTURE),
    m("dilatancy sign in the returned stress", RM,
      "p = p_tr - step.K * b * dl\n    for i", "p = p_tr + step.K * b * dl\n    for i",
      YIELD, PS_LIMIT, FIXTURE),
    m("2G instead of 3G in q = qtr - 3GΔλ", RM,
      "r = q_tr - 3.0 * G * dl + mu * p", "r = q_tr - 2.0 * G * dl + mu * p",
      YIELD, PS_LIMIT, FIXTURE),
    m("trial yield test without μ̄l (the rate law's value at Δλ = 0)", RM,
      "f_tr = q_tr + (beta + mu_bar) * p_tr", "f_tr = q_tr + beta * p_tr",
      YIELD, APEX, FIXTURE),
    m("trial yield test with μ̄ at the old rate, not at Δλ = 0", RM,
      "mu_bar[:] = float(step.mu_bar(0.0)[0])", "mu_bar[:] = step.mu_bar(state.rate[sl])[0]",
      T_RM + "::test_a_trial_beyond_the_static_cone_flows_whatever_the_last_rate", FIXTURE),
    m("rate term with the wrong sign: μ = β − μ̄", RM,
      "mu = b + m\n", "mu = b - m\n",
      YIELD, FIXTURE),
    m("plastic volume change without β", RM,
      "upd.eps_v[sl][cone] += b * dl", "upd.eps_v[sl][cone] += dl",
      YIELD, T_TRI + "::test_plastic_volumetric_strain_tends_to_e_beta_star_eps_star", FIXTURE),
    m("rate = Δλ, not Δλ/Δt", RM,
      "upd.rate[sl][cone] = dl / step.dt", "upd.rate[sl][cone] = dl",
      YIELD, T_TRI + "::test_residual_stress_ratio_is_eq_2_10_at_the_axial_rate", FIXTURE),
    m("consistency derivative without β'Δλ", RM,
      "- mu * K * (b + db * dl)", "- mu * K * b",
      QUADRATIC, FD, FIXTURE),
    m("cone tangent: d = 2G instead of 2G(1 − a)", RM,
      "d = 2.0 * G * (1.0 - a)", "d = 2.0 * G",
      FD, FIXTURE),
    m("cone tangent: γ and δ swapped (tangent transposed)", RM,
      "y = (SQRT6 * G / dr * kb) * n", "y = (SQRT6 * G / dr * K * mu) * n",
      FD, FIXTURE),
    m("apex: plastic volume change p/3K instead of p/K", RM,
      "upd.eps_v[sl][apex] += p_tr[apex] / step.K",
      "upd.eps_v[sl][apex] += p_tr[apex] / (3 * step.K)",
      APEX, FIXTURE),
    m("apex: εs not advanced", RM,
      "    eps_s[apex] += dl\n", "    eps_s[apex] += 0.0 * dl\n",
      APEX, FIXTURE),
    m("elastic matrix with G instead of 2G", MAT + "tensors.py",
      "return K * np.outer(one, one) + 2.0 * G * dev_projector(ncomp)",
      "return K * np.outer(one, one) + G * dev_projector(ncomp)",
      YIELD, FD, FIXTURE),
    m("q = √3‖dev σ‖ instead of √(3/2)", MAT + "tensors.py",
      "SQRT32 = np.sqrt(1.5)", "SQRT32 = np.sqrt(3.0)",
      YIELD, PS_LIMIT, FIXTURE),
]

LAWS_AND_TABLES = [
    m("Eq 2.10 with ε̇s* in the numerator", EVOLUTION,
      "return self.mu_l + jump * r / d, jump * self.rate_star / (d * d)",
      "return self.mu_l + jump * self.rate_star / d, jump * self.rate_star / (d * d)",
      PARAMS + "::test_eq210_limits_half_point_and_inverse", FIXTURE),
    m("Eq 2.10 rate term subtracted: μ̄l − (μ̄u − μ̄l) r/d", EVOLUTION,
      "return self.mu_l + jump * r / d, jump", "return self.mu_l - jump * r / d, jump",
      PARAMS + "::test_eq210_limits_half_point_and_inverse", FIXTURE),
    m("Eq 2.10 derivative off by a factor 2", EVOLUTION,
      "return self.mu_l + jump * r / d, jump * self.rate_star / (d * d)",
      "return self.mu_l + jump * r / d, 2 * jump * self.rate_star / (d * d)",
      QUADRATIC, FD, FIXTURE),
    m("Eq 2.9 peak at εs*/2", EVOLUTION,
      "x = np.asarray(eps_s, dtype=float) / self.eps_star",
      "x = 2 * np.asarray(eps_s, dtype=float) / self.eps_star",
      PARAMS + "::test_eq29_peaks_at_eps_star_and_integrates_to_e_beta_eps", FIXTURE),
    m("Eq 2.9 derivative sign", EVOLUTION,
      "(self.beta_star / self.eps_star) * rest * e", "-(self.beta_star / self.eps_star) * rest * e",
      PARAMS + "::test_eq29_peaks_at_eps_star_and_integrates_to_e_beta_eps", FD, FIXTURE),
    m("table slope zero (β' dropped)", EVOLUTION,
      "return value, np.where(inside, slope[k], 0.0)",
      "return value, np.where(inside, 0.0 * slope[k], 0.0)",
      TABLES + "::test_table_reads_degrees_and_holds_past_the_last_row", FD, FIXTURE),
    m("table not held past its last row (the last segment extrapolated)", EVOLUTION,
      "value = np.where(x >= e[-1], b[-1],", "value = np.where(x > np.inf, b[-1],",
      TABLES + "::test_table_reads_degrees_and_holds_past_the_last_row"),
    m("table ψ read as radians", EVOLUTION,
      "beta = psi_to_beta(np.radians(psi), mapping)", "beta = psi_to_beta(psi, mapping)",
      TABLES + "::test_table_reads_degrees_and_holds_past_the_last_row"),
    m("CSV table loaded without its mapping", EVOLUTION,
      "return cls.from_psi(e, psi, mapping, source=str(path))",
      "return cls.from_psi(e, psi, source=str(path))",
      TABLES + "::test_csv_table_keeps_its_mapping"),
    m("scene table loaded without its psi_mapping", MAT + "params.py",
      "TableDilatancy.from_csv(path, dil.pop(\"psi_mapping\", \"tan\"))",
      "TableDilatancy.from_csv(path)",
      TABLES + "::test_scene_table_keeps_its_mapping"),
    m("plane-strain mapping β = 3 sin ψ/√(3 − sin²ψ)", EVOLUTION,
      "return 3.0 * s / np.sqrt(3.0 + s * s)", "return 3.0 * s / np.sqrt(3.0 - s * s)",
      TABLES + "::test_plane_strain_mapping_matches_the_flow_rule"),
    m("tan-psi law: β* = ψ* in radians, not tan ψ*", MAT + "params.py",
      "PeakDilatancy(math.tan(math.radians(dil.pop(\"psi_star_deg\")))",
      "PeakDilatancy((math.radians(dil.pop(\"psi_star_deg\")))",
      TABLES + "::test_tan_psi_law_is_eq29_with_beta_star_tan_psi_star"),
    m("ψ → β by sin instead of tan", EVOLUTION,
      "        return np.tan(psi)\n", "        return np.sin(psi)\n",
      PARAMS + "::test_psi_mappings",
      TABLES + "::test_table_reads_degrees_and_holds_past_the_last_row"),
    m("plane-strain bound without the β terms", EVOLUTION,
      "np.sqrt(1.0 - beta**2 / 9.0) / (1.0 - mu * beta / 9.0)", "1.0",
      PS_LIMIT),
    m("IMPL-EX tangent without the n̂⊗n̂ term", MAT + "implex.py",
      "soft = dev[None] - nhat[:, :, None] * nhat[:, None, :]", "soft = dev[None]",
      IMPLEX + "::test_tangent_is_the_derivative_of_the_explicit_stress"),
    m("IMPL-EX extrapolation not scaled by the loading", MAT + "implex.py",
      "dl = state.rate * dt * self.scale", "dl = state.rate * dt",
      IMPLEX + "::test_follow_loading_scales_the_extrapolation"),
    m("material driver: σzz held at 0, not at the confining pressure", MAT + "driver.py",
      "[0, 2], [-confining] * 2)", "[0, 2], [-confining, 0.0])",
      T_TRI + "::test_the_path_is_triaxial_compression_at_the_axial_rate"),
]

ANALYSIS = [
    m("acoustic tensor with the normal's components swapped", ACOUSTIC,
      "np.stack([np.cos(phi), np.sin(phi)], axis=-1)",
      "np.stack([np.sin(phi), np.cos(phi)], axis=-1)",
      T_ACOUSTIC + "::test_quartic_coefficients_reproduce_det"),
    m("acoustic tensor without the Mandel √2 weights of the shear row", ACOUSTIC,
      "_WEIGHT = np.array([1.0, 1.0, SQRT2])", "_WEIGHT = np.array([1.0, 1.0, 1.0])",
      T_ACOUSTIC + "::test_elastic_det_is_isotropic"),
    m("band inclination = normal angle (no +90°)", ACOUSTIC,
      "np.mod(np.asarray(phi_deg, dtype=float) + 90.0, 180.0)",
      "np.mod(np.asarray(phi_deg, dtype=float), 180.0)",
      RR),
    m("minimum search: Newton on det' steps uphill", ACOUSTIC,
      "step = np.where(d2 > 0, -d1 / d2, 0.0)", "step = np.where(d2 > 0, d1 / d2, 0.0)",
      RR),
    m("minimum search: the grid's maxima taken for minima", ACOUSTIC,
      "is_min = (det <= left) & (det < right)", "is_min = (det >= left) & (det > right)",
      RR),
    m("Rudnicki–Rice angle 45° + arcsin α (no ½)", ACOUSTIC,
      "theta = 45.0 + 0.5 * np.degrees(np.arcsin(alpha))",
      "theta = 45.0 + np.degrees(np.arcsin(alpha))",
      RR),
    m("Rudnicki–Rice critical hardening without the (β − μ)² term", ACOUSTIC,
      "h_crit = ((1.0 + nu) / (9.0 * (1.0 - nu)) * (beta_r - mu_r) ** 2", "h_crit = (0.0",
      RR),
    m("Rudnicki–Rice hardening modulus without the 1/3", ACOUSTIC,
      "return -np.asarray(p) * np.asarray(dmu_deps_s) / 3.0",
      "return -np.asarray(p) * np.asarray(dmu_deps_s)",
      RR),
    m("band membership rate >= k·mean, not >", BAND,
      "return rate > k * mean", "return rate >= k * mean",
      T_BAND + "::test_a_rate_at_exactly_k_times_the_mean_is_not_in_the_band"),
    m("band segment: Hough normal angle taken as the inclination", BAND,
      "incl = np.mod(phi + 90.0, 180.0)", "incl = np.mod(phi, 180.0)",
      T_BAND + "::test_top_hat_band_width_length_and_averages",
      T_BAND + "::test_single_band_angle_and_width"),
    m("band segment: width reported as the half-width", BAND,
      "float(area[pick].sum() / length)", "float(area[pick].sum() / length / 2)",
      T_BAND + "::test_top_hat_band_width_length_and_averages"),
    m("band segment: length of the centroids' span (no end cells)", BAND,
      "length = float(np.ptp(along)) + cell_size", "length = float(np.ptp(along))",
      T_BAND + "::test_top_hat_band_width_length_and_averages"),
    m("band: μ̄ in and out of the band swapped", BAND,
      "avg(mu_bar, mask), avg(mu_bar, out)", "avg(mu_bar, out), avg(mu_bar, mask)",
      T_BAND + "::test_top_hat_band_width_length_and_averages"),
    m("band: β in and out of the band swapped", BAND,
      "avg(beta, mask), avg(beta, out)", "avg(beta, out), avg(beta, mask)",
      T_BAND + "::test_top_hat_band_width_length_and_averages"),
    m("nucleation: the ridge fit without the background model", ANA + "nucleation.py",
      "return v - (v @ q) @ q.T", "return v",
      T_NUC + "::test_ridge_reads_a_corner_ray_over_a_sloping_background"),
    m("nucleation: the ridge's quadrant not flipped", ANA + "nucleation.py",
      "d[sel] * flip", "d[sel]",
      T_NUC),
    m("step control: grow factor ignored", "fenics_granular/stepping/step_size.py",
      "self.dt = min(self.dt * self.grow, self.dt_nominal)",
      "self.dt = min(self.dt, self.dt_nominal)",
      T_STEP + "::test_after_a_cut_back_the_step_grows_back_by_the_grow_factor"),
]

FINITE_ELEMENTS = [
    m("Mandel strain: γxy instead of √2 εxy", FEM + "equations.py",
      "SQRT2 * e[0, 1]])", "2.0 * e[0, 1]])",
      PATCH + "::test_simple_shear_matches_the_law_at_a_point"),
    m("Jacobian built from the transposed tangent", FEM + "constitutive.py",
      "tan[sel, i, j] = T[:, a, b]", "tan[sel, i, j] = T[:, b, a]",
      T_NEWTON + "::test_taylor_jacobian"),
    m("tractions with the wrong sign", FEM + "equations.py",
      "internal if external is None else internal - external",
      "internal if external is None else internal + external",
      PATCH + "::test_elastic_step_smooth_closed_form_rough_stiffer"),
    m("the problem does not tell the laws the data ratio", FEM + "problem.py",
      "        self.points.follow_loading(s, self.dt, self._dt_last)\n", "",
      LIMIT + "::test_implex_reaches_the_non_associative_plateaus_of_the_fine_meshes", bench=True),
    m("predictor ratio fixed at 1", FEM + "predictor.py",
      "return float(np.mean(s))", "return 1.0",
      T_PRED + "::test_extrapolation_is_scaled_by_the_data_ratio"),
    m("indirect control: ∂r/∂λ with the wrong sign", FEM + "control.py",
      "w.axpy(-1.0, problem.lift_dirichlet(work))\n",
      "w.axpy(-1.0, problem.lift_dirichlet(work))\n            w.scale(-1.0)\n",
      T_CONTROL + "::test_prescribed_expansion_recovers_the_displacement_controlled_step"),
    m("checkpoint restore without matching rows by position", FEM + "restart_rows.py",
      "rows[k] = np.asarray(arrays[k])[at[where]]", "rows[k] = np.asarray(arrays[k])",
      T_CHECKPOINT + "::test_restore_from_shuffled_rows_continues_exactly"),
    m("weak zone: cells within √r of the centre, not r", FEM + "compression.py",
      "cells[d2 <= radius ** 2]", "cells[d2 <= radius]",
      T_MESH + "::test_refinement_zone_and_weak_cells"),
    m("initial-stress yield check never fires", FEM + "inputs.py",
      "> 1e-9 * max(scale, 1.0)", "> 1e9 * max(scale, 1.0)",
      T_INPUTS + "::test_tension_is_outside_a_cohesionless_cone",
      T_INPUTS + "::test_the_yield_surface_is_the_limit"),
    m("cylinder closed form (b/a)^(Kp − 1) without the 1/Kp", LIMIT_PY,
      "closed = (b / a) ** ((kp - 1.0) / kp)", "closed = (b / a) ** (kp - 1.0)",
      CAVITY),
    m("Rankine's active thrust with γH² for γH²/2", LIMIT_PY,
      "rankine = (q * H + 0.5 * gamma * H * H) / kp", "rankine = (q * H + gamma * H * H) / kp",
      WALL),
]

SCENES = [
    m("η regularisation: μ̄u − μ̄l = η, not η·R", "fenics_granular/scenes/plane_strain/setup.py",
      "mu_u=mat.mu_l + eta * _LINEAR_UP_TO", "mu_u=mat.mu_l + eta",
      PS_SETUP + "::test_regularized_rate_independent_is_a_linear_viscosity"),
    m("calibration: Eq 2.10's weights swapped in the fit", FIT,
      "w = rates / (rates + r_star)", "w = r_star / (rates + r_star)",
      CALIBRATE + "::test_eq210_exact_data_recovered_with_any_parameter_fixed"),
    m("calibration: integrated Eq 2.9 without the (1 + x) factor", FIT,
      "(1.0 - (1.0 + x) * np.exp(-x))", "(1.0 - np.exp(-x))",
      CALIBRATE + "::test_dilatancy_fit_with_noise_within_propagated_scatter"),
    m("slope: μ̄ − μ̄l without β", "fenics_granular/scenes/slope/solver.py",
      "np.abs(tau) / sn - beta - law.mu_l", "np.abs(tau) / sn - law.mu_l",
      T_SLOPE + "::test_flow_between_19_and_21_6_degrees_arrests"),
    m("scene: σ1/σ3 as σr/σa", "fenics_granular/scenes/plane_strain/measures.py",
      "\"sigma1_sigma3\": sa / sr}", "\"sigma1_sigma3\": sr / sa}",
      PS_SCENE + "::test_pinned_numbers_and_band_nucleating_at_the_acoustic_angle", bench=True),
]

T_GRAD = "tests/material/test_gradient_law.py"
GRAD_FD = T_GRAD + "::test_coupling_blocks_match_central_differences"
GRAD_FE = "tests/fem/test_gradient_problem.py"
COUPLING, FIELD = MAT + "coupling.py", FEM + "nonlocal_field.py"
GRADIENT = [
    m("gradient friction left out of the trial yield test", RM,
      "        f_tr += c0 * p_tr\n", "        f_tr += 0.0 * p_tr\n",
      T_GRAD + "::test_gradient_friction_raises_the_yield_stress_by_g_times_the_excess"),
    m("gradient friction without its g Δλ slope in r'", RM,
      "            dm = dm + self.g\n", "            dm = dm + 0.0\n", GRAD_FD),
    m("coupling: dΔλ/dε̄ with the wrong sign", COUPLING,
      "d_dl_d_ebar = step.g * p / dr", "d_dl_d_ebar = -step.g * p / dr", GRAD_FD),
    m("coupling: dσ/dε̄ without the dilatancy part of dp/dΔλ", COUPLING,
      "(K * slope) * one) * d_dl_d_ebar", "(K * mu) * one) * d_dl_d_ebar", GRAD_FD),
    m("field rows: the coupling block dεs/dε without the row scale c", FIELD,
      "j_eu = -c * ufl.inner(self.d_source_d_strain, strain(du)) * w * dx",
      "j_eu = -ufl.inner(self.d_source_d_strain, strain(du)) * w * dx",
      GRAD_FE + "::test_block_jacobian_matches_finite_differences"),
    m("field rows: the source's ε̄-derivative dropped from the Jacobian", FIELD,
      "j_ee = self.field_jacobian(w, de) - c * self.d_source_d_field * de * w * dx",
      "j_ee = self.field_jacobian(w, de)",
      GRAD_FE + "::test_block_jacobian_matches_finite_differences"),
    m("field equation: ε̄ − 2ℓ²∇²ε̄ = εs (a wrong length)", FIELD,
      "self.scale * (e * w + self.length ** 2 * ufl.inner(",
      "self.scale * (e * w + 2 * self.length ** 2 * ufl.inner(",
      "tests/fem/test_gradient_width.py::test_the_zone_width_follows_the_internal_length_and_the"
      "_gradient_modulus"),
    m("regularised limit loads: g halved, below the cone's short-wave deficit",
      "fenics_granular/studies/limit_load_bench.py",
      "GRADIENT_MODULUS = 500.0", "GRADIENT_MODULUS = 250.0",
      LIMIT + "::test_the_regularised_wall_keeps_short_waves_elliptic_and_collapses_at_rankine"),
    m("mesh distributed by PT-Scotch again (a new partition on every run)", FEM + "mesh.py",
      "                                                           graph_partitioner(fallback))",
      "                                                           None)",
      "tests/fem/test_partition.py::test_the_package_meshes_are_partitioned_alike_on_every_run"),
    m("PETSc options taken out of the database after setFromOptions", FEM + "petsc_options.py",
      "        read = _set_from_options(obj, prefix, after, check_spelling)\n",
      "        read = _set_from_options(obj, prefix, after, check_spelling)\n"
      "        for k in options:\n            db.delValue(prefix + k)\n",
      "tests/fem/test_options_apex.py::test_options_read_at_the_first_factorisation_reach_it"),
    m("indirect control: the path's slope dc/dλ without the tangent's solve", FEM + "control.py",
      "            problem.linear_solver.solve(w, b)\n", "            w.copy(b)\n",
      T_CONTROL + "::test_sensitivity_is_the_slope_of_the_equilibrium_path"),
    m("long-wave tangent without the field's own response (a / (1 − b) → a)",
      MAT + "coupling.py",
      "    return tangent + d[:, :, None] * (a / (1.0 - b)[:, None])[:, None, :]\n",
      "    return tangent + d[:, :, None] * a[:, None, :]\n",
      "tests/material/test_gradient_law.py::test_long_wave_tangent_is_the_local_laws_where_the_"
      "field_equals_the_local_strain"),
    m("adaptive band fit that never widens its cut-off", BAND,
      "        scale = max(scale, 2.0 * half)\n", "        scale = max(scale, 1.0 * half)\n",
      T_BAND + "::test_the_adaptive_fit_sees_a_band_many_cells_wide"),
    m("indirect control on [u, ε̄]: ∂r/∂λ without the field rows", FEM + "equations.py",
      "        compat.apply_lifting(be, [self._J_blocks[1][0]], [self.bcs], [], 1.0)\n",
      "        pass\n",
      T_CONTROL + "::test_prescribed_expansion_recovers_the_displacement_controlled_step"),
]

MUTANTS = RETURN_MAP + LAWS_AND_TABLES + ANALYSIS + FINITE_ELEMENTS + SCENES + GRADIENT
