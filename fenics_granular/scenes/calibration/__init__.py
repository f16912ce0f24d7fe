"""Calibration of Eq 2.10 and Eq 2.9 from triaxial data (§3.1), numpy only.

    data     load_data (the data TOML), parse_fix
    fit      least-squares fits (variable projection) and their standard errors
    run      calibrate: the fits the data allow, as one report
    report   Markdown tables;  figures: Fig 4b / Fig 5 analogues
    cli      add_arguments, run (`python3 -m fenics_granular calibrate`)
    calibrate_dem.toml (the paper's two DEM points)
"""
