"""Step sizes and restart files of a load-stepped run (numpy and the standard library only).

    step_size      StepControl (step size, cut-back, growth), advance (a step), SteppingError
    restart_files  Checkpoint (one .npz per rank + a JSON pointer), load_pieces, truncate_csv
    progress       Progress (fraction of the target, ETA from the recent rate), format_eta

(`fem.control` is another thing: the indirect control of a load parameter within one step;
`fem.restart_rows` matches the rows these files hold to a mesh's partition.)
"""
from .progress import Progress, format_eta
from .restart_files import Checkpoint, load_pieces, read_meta, truncate_csv
from .step_size import StepControl, SteppingError, advance

__all__ = ["Checkpoint", "load_pieces", "read_meta", "truncate_csv", "StepControl",
           "SteppingError", "advance", "Progress", "format_eta"]
