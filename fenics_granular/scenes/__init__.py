"""Declarative scenes read from TOML: each uses only the layers it needs.

One scene package per scene, holding its set-up, run, report, figures, command line and data
files: `plane_strain` (§4.2, dolfinx), `triaxial` (§3), `slope` (§4.1), `calibration` (§3.1),
the last three numpy only.  `config` reads the TOML files and finds the packaged ones by name.
"""
