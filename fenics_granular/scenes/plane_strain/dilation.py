"""The idealized Fig 13 dilation-angle table of the plane-strain scene, made from three numbers.

The paper describes the measured dilation angle only in words (no digitized values): inside the
band it rises to a peak and decays towards zero after localization at about 3 % axial strain.
`mooney_table` is that shape: a sin² rise to ψ_peak at εs = eps_peak, then an exponential decay
over eps_decay, ψ = 0 at εs = 1 (critical state, held beyond the last row).  `write_table`
writes it as the scene's CSV with a header saying how it was made; the shipped
`dilation_mooney.csv` is `write_table` at the values of the calibration (`study experiment`,
docs/plane_strain.md), and a test keeps the two identical.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

RISE_ROWS = 10           # rows of the rise, evenly spaced in εs
DECAY_ROWS = 15          # rows of the decay, spaced quadratically (denser near the peak)
DECAY_SPAN = 0.6         # εs covered by the decay rows beyond the peak

HEADER = ("""\
# Idealized dilation angle of the Mooney et al. (1998) plane-strain test, paper §4.2, Fig 13.
# NOT MEASURED DATA: no digitized values of Fig 13 exist.  The paper only describes the curve:
# inside the band the dilation angle rises to a peak and then decays towards zero after
# localization at about 3 % global axial strain; outside the band it is held constant after
# localization (immaterial: that material unloads elastically).  One law beta(eps_s) gives both,
# since material outside the band stops straining plastically and keeps its beta.
# Made by fenics_granular.scenes.plane_strain.dilation.write_table (edit freely, see README):
#   peak psi = {psi_peak:g} deg (beta = tan psi by Eq 4.3) at eps_s = {eps_peak:g};
#   rise psi = {psi_peak:g} sin^2(pi/2 eps_s/{eps_peak:g}); """  # one line of the table, two here
          """decay psi = {psi_peak:g} exp(-(eps_s - {eps_peak:g})/{eps_decay:g}),
#   i.e. towards zero over the plastic shear strains the band reaches by 8.5 % axial strain;
#   psi = 0 at eps_s = 1 and held beyond the last row (critical state).
# eps_peak is calibrated (`python3 -m fenics_granular study experiment`) so that the band
# localizes at the experiment's 3 % axial strain.
# Why the peak angle: with mu_u = 1.5 the friction mu = mu_bar + beta inside a fast band must stay
# below the plane-strain bound (sin phi_ps < 1, Material.check_plane_strain): mu_u + tan(psi) < 1.68
# needs psi < ~9.8 deg.  With a 15 deg peak the band reaches the bound at high rates, the cone no
# longer holds the band's stress in plane strain and the rate-dependent run stalls (tried: 4 mm
# mesh, strain rates in the band -> 1e8).  Why the exp decay: a faster one (psi -> 0 by
# eps_s = 0.1) makes the band soften faster than the sample unloads elastically (snap-back).
# Columns: eps_s = accumulated plastic shear strain (Eq 2.3, dimensionless), psi_deg = dilation
# angle in degrees; linear interpolation between rows.  Replace it by pointing
# [material] dilatancy.file in the scene TOML at another CSV with the same two columns;
# psi_mapping = "tan" (Eq 4.3, default) or "plane-strain".
""")


def mooney_table(psi_peak_deg=9.5, eps_peak=0.015, eps_decay=0.1):
    """(eps_s, psi_deg) rows of the idealized Fig 13 curve (module docstring)."""
    rise = eps_peak * np.arange(RISE_ROWS + 1) / RISE_ROWS
    decay = eps_peak + DECAY_SPAN * (np.arange(1, DECAY_ROWS + 1) / DECAY_ROWS) ** 2
    psi_rise = psi_peak_deg * np.sin(0.5 * np.pi * rise / eps_peak) ** 2
    psi_decay = psi_peak_deg * np.exp(-(decay - eps_peak) / eps_decay)
    eps = np.concatenate([rise, decay, [1.0]])
    psi = np.concatenate([psi_rise, psi_decay, [0.0]])
    return eps, psi


def table_text(psi_peak_deg=9.5, eps_peak=0.015, eps_decay=0.1):
    """The CSV text (header and rows) of `mooney_table`."""
    eps, psi = mooney_table(psi_peak_deg, eps_peak, eps_decay)
    head = HEADER.format(psi_peak=psi_peak_deg, eps_peak=eps_peak, eps_decay=eps_decay)
    rows = "".join(f"{e:.5f},{p:.4f}\n" for e, p in zip(eps, psi))
    return head + "eps_s,psi_deg\n" + rows


def write_table(path, psi_peak_deg=9.5, eps_peak=0.015, eps_decay=0.1):
    """Write `table_text` to `path`; returns the path."""
    Path(path).write_text(table_text(psi_peak_deg, eps_peak, eps_decay))
    return Path(path)
