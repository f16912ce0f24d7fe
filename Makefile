# The two quick-start commands: `make demo` (main job) and `make test` (test suite).
# Both install what is missing first (scripts/setup.sh: Debian's FEniCSx stack).
PY := /usr/bin/python3
NP ?= 2
# where `make demo` writes (the Docker image sets OUT=/out, a mounted folder)
OUT ?= results
export OMPI_ALLOW_RUN_AS_ROOT := 1
export OMPI_ALLOW_RUN_AS_ROOT_CONFIRM := 1
export OMPI_MCA_rmaps_base_oversubscribe := 1
# Open MPI 5 (Debian 13) reads this one instead
export PRTE_MCA_rmaps_default_mapping_policy := :oversubscribe
# a stray PETSC_DIR breaks `import dolfinx` on Debian
unexport PETSC_DIR
# the demos import the package as a user's script does: from this source tree (no install needed)
export PYTHONPATH := $(CURDIR)$(if $(PYTHONPATH),:$(PYTHONPATH))

.PHONY: setup demo test bench docs
setup:
	bash scripts/setup.sh

# the headline: plane strain at h = 4 mm on $(NP) ranks (history, newton, summary, XDMF, Figs 14/16/17),
# then Figs 15–17 (three models, meshes 8 and 4 mm) in plane_strain/compare; ≈ 3 min on 2 cores
demo: setup
	mpirun -n $(NP) $(PY) demos/plane_strain.py --out $(OUT)/plane_strain
	mpirun -n $(NP) $(PY) demos/plane_strain.py --out $(OUT)/plane_strain/compare --compare \
		--mesh-size 8 --fine-mesh 4 --quiet

test: setup
	$(PY) -m pytest -q tests

bench: setup
	$(PY) -m fenics_granular bench material

# the API reference and the guide pages (Sphinx + MyST from Debian), warnings as errors;
# open docs/_build/html/index.html
docs: setup
	$(PY) -m sphinx -b html -W --keep-going docs docs/_build/html

# Reproduction checks; each installs what it needs and exits non-zero on failure.
# check-docker: build the image with a local daemon and base image, run the tests and the
# demo in it. check-paraview: render the plane-strain shear strain with pvbatch, print the
# PNG path. check-debian13: the test suite in a Debian 13 chroot (DEBIAN13_ROOT, default .chroot/trixie).
.PHONY: check-docker check-paraview check-debian13
check-docker:
	bash docker/build-local.sh -- bash docker/check-image.sh

check-paraview:
	bash scripts/check_paraview.sh

check-debian13:
	bash scripts/debian13.sh
