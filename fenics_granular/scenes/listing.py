"""List every packaged scene file: its name (for --scene), its subcommand and what it is."""
import re

from .config import packaged_scenes

COMMANDS = {"plane_strain": "plane-strain", "triaxial": "triaxial", "slope": "slope",
            "calibration": "calibrate"}             # scene sub-package -> subcommand


def add_arguments(p):
    p.add_argument("--paths", action="store_true", help="print each scene file's path as well")


def scenes_of(command):
    """Names of the packaged scenes that `command` (a subcommand) runs."""
    return [name for name, path in packaged_scenes().items()
            if COMMANDS.get(path.parent.name) == command]


def description(path):
    """The first sentence of the comment block at the top of a scene file."""
    lines = []
    for line in path.read_text(encoding="utf-8").splitlines():
        text = line.lstrip("#").strip()
        if not line.startswith("#") or (not text and lines):
            break
        if text:
            lines.append(text)
    words = " ".join(lines)
    end = re.search(r"\.(?=\s+[A-Z]|\s*$)", words)
    return words[: end.end()] if end else words


def run(args):
    scenes = packaged_scenes()
    width = max(map(len, scenes))
    for name, path in scenes.items():
        command = COMMANDS.get(path.parent.name, path.parent.name)
        print(f"{name:{width}s}  {command:12s}  {description(path)}")
        if args.paths:
            print(f"{'':{width}s}  {path}")
    print("\nrun one with: fenics-granular SUBCOMMAND --scene NAME (or --scene path/to/your.toml)")
    return 0
