"""Granular flow down an infinite slope (§4.1, Figs 10-12): a 1D layer, numpy only.

    setup    the scene's tables + command-line flags (configure), make_scheme, choose_dt
    solver   Layer, ImplicitScheme, PaperScheme and their time-step bounds
    run      simulate (from rest to steady flow, rest or the end), run_case
    report   classify, time_to_steady, summarize, write_run (CSV + summary.json)
    figures  Figs 10-12 and the single run's figure
    cli      add_arguments, run (`python3 -m fenics_granular slope`)
    slope.toml
"""
