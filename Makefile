# Two commands do everything on a fresh clone (Python 3.11 + pip only):
#   make reproduce   the full study with snakemake -j2
#   make test        the whole test suite (unit, property, miniature workflow)
#   make test-unit   the fast tests alone (tests/unit, no workflow run)
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: reproduce test test-unit test-cluster bench clean kernels

$(STAMP): pyproject.toml
	@echo "== set-up: a virtual environment with the pinned packages (.venv; once, 1-3 min)"
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $(STAMP)

# The numba fit kernels compiled once into their cache (src/actiondecomp/gaussians/__pycache__),
# with a one-line message; warm, this only loads the cache (~2 s)
kernels: $(STAMP)
	@$(BIN)/python -m actiondecomp.gaussians.warmup

# The dataset name of config.yaml (results/<dataset>/); override with DATASET=...
DATASET ?= $(shell sed -n 's/^dataset:[[:space:]]*\([^[:space:]#]*\).*/\1/p' config.yaml)

reproduce: kernels
	@echo "== the study: snakemake -j2 (results/$(DATASET)/; a few minutes on 2 cores, one line per finished job)"
	$(BIN)/snakemake -j2 --quiet rules
	@echo "== the HTML report: results/$(DATASET)/report.html"
	$(BIN)/snakemake --report results/$(DATASET)/report.html

# -n 2 --dist loadfile: two pytest-xdist workers, each file's tests on one of them
# (tests/conftest.py); --durations=25: the slowest tests, so that a slow one stays visible
test: kernels
	$(BIN)/snakefmt --check Snakefile workflow/rules
	$(BIN)/snakemake --lint
	$(BIN)/python -m pytest -q -n 2 --dist loadfile --durations=25

test-unit: kernels
	$(BIN)/python -m pytest -q --durations=25 tests/unit

# Slurm profile test (root): installs Debian's Slurm, MUNGE, slurmdbd + MariaDB
# if missing, runs the miniature workflow locally and through profiles/slurm on
# a one-node cluster, compares the outputs byte for byte (~3-4 min)
test-cluster: $(STAMP)
	bash tests/cluster/run_cluster_test.sh

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_fit_gaussians.py

clean:
	rm -rf results/* .snakemake
	touch results/.gitkeep
