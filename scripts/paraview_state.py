"""ParaView GUI: load a results folder of dolfinx XDMF files, coloured by eps_s at the last step.

    cd CHECKOUT && paraview --script=scripts/paraview_state.py
    cd CHECKOUT && FENICS_GRANULAR_RESULTS=/abs/path/to/results \\
        paraview --script=scripts/paraview_state.py

or, in a running ParaView: View > Python Shell > Run Script. Start ParaView in the checkout:
the GUI does not tell a script where it lives. The folder defaults to results/plane_strain of
the checkout. Every field of every `.xdmf` there (fenics_granular writes one
field per file) becomes a pipeline source named after the field;
only the accumulated plastic shear strain eps_s (or FENICS_GRANULAR_ARRAY) is shown, the other
fields stay hidden with their own colouring set up: tick their eye icon to compare.
The time control starts at the last step; play it to watch the band form.
"""
import glob
import os
import sys

from paraview import simple as pv

# The GUI runs --script files without __file__: then the checkout is the working directory.
_this = globals().get("__file__") or os.path.join(os.getcwd(), "scripts", "paraview_state.py")
HERE = os.path.dirname(os.path.abspath(_this))
sys.path.insert(0, HERE)
import paraview_render as render  # noqa: E402  (after the path set-up)

RESULTS = os.environ.get("FENICS_GRANULAR_RESULTS",
                         os.path.join(HERE, "..", "results", "plane_strain"))
SHOWN = os.environ.get("FENICS_GRANULAR_ARRAY", render.DEFAULT_ARRAY)


def load(results=RESULTS, shown=SHOWN):
    files = sorted(glob.glob(os.path.join(os.path.abspath(results), "*.xdmf")))
    if not files:
        raise render.RenderError(f"no .xdmf files in {os.path.abspath(results)}")
    fields = []
    for path in files:
        for name in render.field_names(path):
            source, association, times = render.open_field(path, name)
            pv.RenameSource(name, source)
            fields.append((name, source, association, times[-1]))
    if not fields:
        raise render.RenderError(f"no fields in the .xdmf files of {os.path.abspath(results)}")
    # Colour ranges are taken at the view time: go to the last step first.
    scene = pv.GetAnimationScene()
    scene.UpdateAnimationUsingDataTimeSteps()
    scene.AnimationTime = max(f[3] for f in fields)
    view = pv.GetActiveViewOrCreate("RenderView")
    for name, source, association, _ in fields:
        if hasattr(source, "Input"):  # an ExtractBlock: keep its whole-file reader out of sight
            pv.Hide(source.Input, view)
        display = render.show_field(source, name, association, view)
        if name != shown:
            pv.Hide(source, view)
            display.SetScalarBarVisibility(view, False)
    pv.Render(view)
    return view


load()
