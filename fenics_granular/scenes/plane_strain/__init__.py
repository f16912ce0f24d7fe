"""Plane-strain compression with a shear band (§4.2): the headline scene.

    setup     PlaneStrainSetup: the scene TOML as validated numbers (no dolfinx)
    specimen  Specimen: mesh, space, platens, weak disc, PlasticityProblem (dolfinx)
    loading   Loading: axial control and lateral-expansion control past a snap-back
    measures  Measures: global stresses, band report, acoustic tensor of the committed step
    tracking  Tracker: acoustic onset, nucleating band, localization over the steps
    run       run_scene: the step loop (history.csv, newton.csv, frames, checkpoints)
    frames    per-rank XDMF frames and the XDMF files written from them
    report    summary.json, figures and contours at the end
    figures   Figs 14-17 and the band evolution
    compare   --compare (Fig 15)
    cli       add_arguments, run (`python3 -m fenics_granular plane-strain`)
    plane_strain.toml, plane_strain_140x40.toml, dilation_mooney.csv
"""
