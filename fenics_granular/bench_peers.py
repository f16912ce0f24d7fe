"""`bench peers --peer PATH`: the peer's thick cylinder and ours, side by side, in one sitting.

The peer is bleyerj/comet-fenicsx, tours/nonlinear_problems/plasticity/plasticity.py, read
from the path the user gives (the project holds no copy of it; docs/peers.md says where to get
it).  A scratch copy outside the checkout gets the edits the run needs and nothing else: for
dolfinx >= 0.9 the two renames `.vector` → `.x.petsc_vec` and `scale=` → `alpha=` (in
apply_lifting / set_bc), and its `hsize = ...` line set to the mesh size of the run.

For each mesh size (the published 0.2 m and a refined one, ~1e5 dofs by default) and rank
count, both sides run under mpirun (`bench_peers_worker`), each in its own process; the
table gives the wall per Newton iteration and its split, iterations per load step, loop and
whole-run wall, peak memory per rank, the agreement of the two load–displacement curves and
our perfectly plastic plateau against q_lim.  A first unreported run of each side at the
published size warms the JIT caches.
"""
from __future__ import annotations

import functools
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from .errors import require

RENAMES = ((r"\.vector\b", ".x.petsc_vec"),)
WANTED = "the path of the peer's plasticity.py (see docs/peers.md)"
PARTS = ("constitutive", "assembly", "factorisation", "triangular solve", "other")


def scratch_copy(peer, h, folder):
    """The peer's file with the run's edits (`edited`), written into `folder` → its path."""
    import dolfinx

    text = edited(_read_peer(peer), h, dolfinx.__version__)
    require("--peer", str(peer), text is not None,
            "the published plasticity.py (one 'hsize = ...' line)")
    path = Path(folder) / f"peer_h{h:g}.py"
    path.write_text(text, encoding="utf-8")
    return path


def edited(text, h, version):
    """`text` with the mesh size h [m] on its `hsize = ...` line and, for dolfinx `version`
    >= 0.9, the two renames; None without exactly one such line."""
    if tuple(int(v) for v in version.split(".")[:2]) >= (0, 9):
        for old, new in RENAMES:
            text = re.sub(old, new, text)
        lines = text.split("\n")
        lifting = re.compile(r"apply_lifting|set_bc")
        text = "\n".join(line.replace("scale=", "alpha=") if lifting.search(line) else line
                         for line in lines)
    text, n = re.subn(r"^hsize = .*$", f"hsize = {h!r}", text, flags=re.M)
    return text if n == 1 else None


def _read_peer(peer):
    require("--peer", peer, peer is not None, WANTED)
    path = Path(peer)
    require("--peer", str(peer), path.is_file(), WANTED)
    text = path.read_text(encoding="utf-8")
    require("--peer", str(peer), "constitutive_update" in text and "q_lim" in text,
            "comet-fenicsx's tours/nonlinear_problems/plasticity/plasticity.py")
    return text


def _check(args):
    import dolfinx

    _read_peer(args.peer)
    require("--refined-h", args.refined_h, 0 < args.refined_h <= 0.2, "in (0, 0.2] (m)")
    require("--ranks", args.ranks, all(1 <= r <= 64 for r in args.ranks), "rank counts in [1, 64]")
    version = tuple(int(v) for v in dolfinx.__version__.split(".")[:2])
    require("dolfinx", dolfinx.__version__, version >= (0, 8),
            ">= 0.8 (the peer's API): run the bench in the Debian 13 chroot (docs/peers.md)")


def _worker(ranks, side, arg, folder, tag):
    """Run one side on `ranks` ranks → its record, plus the whole run's wall [s]."""
    out = Path(folder) / f"{tag}.json"
    cmd = ["mpirun", "-n", str(ranks), sys.executable, "-m", "fenics_granular.bench_peers_worker",
           side, str(arg), str(out)]
    env = dict(os.environ, PYTHONPATH=str(Path(__file__).resolve().parents[1]))
    t0 = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, text=True, env=env)
    wall = time.perf_counter() - t0
    if done.returncode != 0:
        raise RuntimeError(f"bench peers: {side} h = {arg} on {ranks} rank(s) failed "
                           f"(exit {done.returncode}):\n{done.stdout[-2000:]}{done.stderr[-4000:]}")
    record = json.loads(out.read_text(encoding="utf-8"))
    record["run_wall"] = wall
    return record


def split(record):
    """Seconds per Newton iteration: total and `PARTS` (factorisation: PETSc's PCSetUp,
    triangular solve: PCApply; other: the rest of the loop, e.g. vector updates, SNES)."""
    its = max(sum(record["iterations"]), 1)
    parts = {k: record["times"].get(k, 0.0) for k in PARTS[:2]} | record["events"]
    parts["other"] = record["wall"] - sum(parts.values())
    return record["wall"] / its, {k: v / its for k, v in parts.items()}


def agreement(peer, ours):
    """max over the load steps of |u_ours − u_peer| / |u_peer| (inner-radius displacement);
    inf when a side stopped early."""
    if len(peer["u"]) != len(ours["u"]):
        return float("inf")
    return max(abs(a - b) / abs(b) for a, b in zip(ours["u"], peer["u"]))


def _rows(peer, ours):
    (tp, sp), (to, so) = split(peer), split(ours)
    rows = [("wall per Newton iteration [s]", tp, to)]
    rows += [(f"  {k}", sp[k], so[k]) for k in PARTS]
    rows += [("Newton iterations (total)", sum(peer["iterations"]), sum(ours["iterations"])),
             ("loop wall [s]", peer["wall"], ours["wall"]),
             ("whole run wall [s] (mpirun, imports, mesh, JIT)", peer["run_wall"],
              ours["run_wall"])]
    return rows


def _fmt(v):
    return f"{v:10d}" if isinstance(v, int) else f"{v:10.4g}"


def report(say, h, peer, ours):
    """Print one sitting's comparison at one mesh size and rank count."""
    say(f"\n== h = {h:g} m, {peer['dofs']} dofs (peer) / {ours['dofs']} (ours), "
        f"{peer['ranks']} rank(s)")
    say(f"{'':50s} {'peer':>10s} {'ours':>10s} {'ours/peer':>10s}")
    for label, a, b in _rows(peer, ours):
        ratio = b / a if a else float("nan")
        say(f"{label:50s} {_fmt(a)} {_fmt(b)} {ratio:10.3f}")
    say(f"{'peak memory per rank [MB]':50s} {_mb(peer):>10s} {_mb(ours):>10s}")
    same = "same" if peer["iterations"] == ours["iterations"] else "DIFFER"
    say(f"iterations per load step ({same}):\n  peer {peer['iterations']}\n"
        f"  ours {ours['iterations']}")
    say(f"load-displacement curves, max_k |u_ours - u_peer| / |u_peer| over {len(peer['u'])} "
        f"steps: {agreement(peer, ours):.2e}  (u_x at (Ri, 0) after the last step: "
        f"peer {peer['u'][-1]:.6e} m, ours {ours['u'][-1]:.6e} m)")
    say(f"not in ours' loop: the bench's evaluation of the peer's r0 = r(u_n) under the new load, "
        f"{ours['r0_wall']:.3g} s (the peer's is its first assemble_rhs of a step)")


def _mb(record):
    return "/".join(f"{m:.0f}" for m in record["memory"])


def run(args, say=None):
    """The sitting: warm-up, then every mesh size × rank count, peer then ours."""
    say = say or functools.partial(print, flush=True)      # each table as soon as it is measured
    _check(args)
    sizes = (0.2, args.refined_h)
    say(f"bench peers: peer file {args.peer}; mesh sizes {sizes} m; ranks {args.ranks}; "
        f"{time.strftime('%Y-%m-%d %H:%M:%S %Z')}; load average {os.getloadavg()[0]:.2f}")
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="fg-peers-") as folder:
        _worker(1, "peer", scratch_copy(args.peer, sizes[0], folder), folder, "warm-peer")
        _worker(1, "ours", sizes[0], folder, "warm-ours")
        for h in sizes:
            script = scratch_copy(args.peer, h, folder)
            for ranks in args.ranks:
                tag = f"h{h:g}-n{ranks}"
                peer = _worker(ranks, "peer", script, folder, "peer-" + tag)
                ours = _worker(ranks, "ours", h, folder, "ours-" + tag)
                report(say, h, peer, ours)
            c = _worker(args.ranks[0], "collapse", h, folder, f"collapse-h{h:g}")
            say(f"perfectly plastic plateau (ours, H = 0, inner radius driven outward, "
                f"{c['steps']} steps, {args.ranks[0]} rank(s)): "
                f"q/q_lim = {c['plateau_over_qlim']:.6f}, "
                f"error {100 * c['error']:+.4f} %")
    say(f"\nbench peers: {time.perf_counter() - t0:.0f} s in all; load average now "
        f"{os.getloadavg()[0]:.2f}")
    return 0
