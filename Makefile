# The two quick-start commands: `make demo` (main job) and `make test` (test suite).
# Both install what is missing first (scripts/setup.sh: Debian's FEniCSx stack).
PY := /usr/bin/python3
NP ?= 2
export OMPI_ALLOW_RUN_AS_ROOT := 1
export OMPI_ALLOW_RUN_AS_ROOT_CONFIRM := 1
export OMPI_MCA_rmaps_base_oversubscribe := 1
# a stray PETSC_DIR breaks `import dolfinx` on Debian
unexport PETSC_DIR

.PHONY: setup demo test bench
setup:
	bash scripts/setup.sh

demo: setup
	$(PY) -m fenics_granular triaxial --rates --out results/triaxial

test: setup
	$(PY) -m pytest -q tests

bench: setup
	$(PY) -m fenics_granular bench material
