"""Triaxial compression at a material point (§3, Figs 6-8), numpy only.

    run      run_one (one load path), write_history, summarize, progress
    figures  Figs 6, 7, 8b and the single run's curves
    cli      add_arguments, run (`python3 -m fenics_granular triaxial`)
    triaxial.toml
"""
