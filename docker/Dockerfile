# fenics_granular on Debian 12 with Debian's own FEniCSx stack (dolfinx 0.5.2).
#   docker build --network=host -t fenics-granular -f docker/Dockerfile .
#   docker run --rm -v "$PWD/out:/out" fenics-granular          # default demo -> ./out
#   docker run --rm fenics-granular make test                   # test suite
# See docker/README.md; docker/build-local.sh builds it with no registry at hand.
FROM debian:bookworm

# --no-install-recommends keeps the image small; then python3-h5py is needed
# explicitly (meshio reads XDMF through it), python3-wheel for `pip install .`
# in a venv (setuptools 66 has no bdist_wheel of its own), make for the targets,
# libopenblas0-serial so MUMPS does not run on the reference BLAS (2.5x slower),
# Sphinx and MyST because the suite builds the docs.
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
      python3-dolfinx-real python3-gmsh python3-meshio python3-matplotlib \
      python3-pytest python3-h5py python3-venv python3-wheel openmpi-bin make \
      libopenblas0-serial python3-sphinx python3-myst-parser \
 && rm -rf /var/lib/apt/lists/*

# Containers run as root; the last variable silences Open MPI's
# "Read -1, expected 4096, errno = 1" (no cross-memory attach in a container).
ENV OMPI_ALLOW_RUN_AS_ROOT=1 \
    OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 \
    OMPI_MCA_btl_vader_single_copy_mechanism=none \
    OMPI_MCA_rmaps_base_oversubscribe=1 \
    MPLBACKEND=Agg \
    OUT=/out

WORKDIR /opt/fenics_granular
# "Install" the checkout for Debian's python (the only one with dolfinx) by a .pth
# file: imports work from any directory and the tree stays editable for `make`.
# (pip would need python3-wheel and buys nothing here: there are no pip dependencies.)
RUN echo /opt/fenics_granular > /usr/lib/python3/dist-packages/fenics_granular.pth \
 && printf '#!/bin/sh\nexec /usr/bin/python3 -m fenics_granular "$@"\n' > /usr/local/bin/fenics-granular \
 && chmod +x /usr/local/bin/fenics-granular
COPY . .

VOLUME /out
CMD ["make", "demo"]
