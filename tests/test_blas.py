"""`fenics_granular.blas` names the BLAS/LAPACK a process runs on and flags the reference one."""
from fenics_granular.blas import loaded_blas

REFERENCE = """\
7f0a1000-7f0a2000 r-xp 00000000 fe:01 1 /usr/lib/x86_64-linux-gnu/blas/libblas.so.3.11.0
7f0a3000-7f0a4000 r-xp 00000000 fe:01 2 /usr/lib/x86_64-linux-gnu/lapack/liblapack.so.3.11.0
7f0a5000-7f0a6000 r-xp 00000000 fe:01 3 /usr/lib/x86_64-linux-gnu/libpetsc_real.so.3.18.5
"""
OPENBLAS = """\
7f0a1000-7f0a2000 r-xp 00000000 fe:01 1 /usr/lib/x86_64-linux-gnu/openblas-serial/libblas.so.3
7f0a3000-7f0a4000 r-xp 00000000 fe:01 2 /usr/lib/x86_64-linux-gnu/openblas-serial/libopenblas-r0.3.21.so
"""


def test_reference_blas_is_flagged(tmp_path):
    (tmp_path / "maps").write_text(REFERENCE)
    libs, reference = loaded_blas(str(tmp_path / "maps"))
    assert reference
    assert [p.rsplit("/", 1)[1] for p in libs] == ["libblas.so.3.11.0", "liblapack.so.3.11.0"]


def test_openblas_is_not_flagged(tmp_path):
    (tmp_path / "maps").write_text(OPENBLAS)
    libs, reference = loaded_blas(str(tmp_path / "maps"))
    assert not reference and len(libs) == 2 and all("openblas" in p for p in libs)


def test_this_process_after_numpy():
    import numpy  # noqa: F401  (loads a BLAS)
    libs, _ = loaded_blas()
    assert libs, "numpy is linked against a BLAS; /proc/self/maps should show it"
