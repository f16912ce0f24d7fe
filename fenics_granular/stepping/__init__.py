"""Step control and checkpoint files of a load-stepped run (numpy and the standard library only).

    step_control  StepControl (step size, cut-back, growth), advance (one accepted step), SteppingError
    checkpoint    Checkpoint (one .npz per rank + a JSON pointer), load_pieces, truncate_csv
    progress      Progress (fraction of the target, ETA from the recent rate), format_eta
"""
from .checkpoint import Checkpoint, load_pieces, read_meta, truncate_csv
from .progress import Progress, format_eta
from .step_control import StepControl, SteppingError, advance

__all__ = ["Checkpoint", "load_pieces", "read_meta", "truncate_csv", "StepControl", "SteppingError",
           "advance", "Progress", "format_eta"]
