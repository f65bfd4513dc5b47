# The two commands of a fresh machine:
#   make run    the smoke-scale study end to end (figures in results/smoke/figures/)
#   make test   the test suite
# Each creates the virtual environment .venv when it is missing.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
CORES ?= 2
SCALE ?= smoke

.PHONY: run figures report test venv bench clean-results

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e ".[test,lammps,slurm]"
	touch $(STAMP)

venv: $(STAMP)

# A run killed halfway (even by SIGKILL) resumes with the same command: the stale lock is
# removed when no Snakemake runs here, and the jobs that were cut are redone.
# results/$(SCALE)/run.json records the run: commit, config hash, start, end, wall time,
# cores, machine, CPU time per rule (incline.workflow.runinfo).
run: $(STAMP)
	$(BIN)/python -m incline.workflow.recover . -- --config scale=$(SCALE)
	resumed=$$(test -d results/$(SCALE)/benchmarks && echo yes || echo no); \
	start=$$(date -u +%Y-%m-%dT%H:%M:%SZ); \
	$(BIN)/snakemake --cores $(CORES) --config scale=$(SCALE) --printshellcmds --rerun-incomplete && \
	$(BIN)/python -m incline.workflow.runinfo results/$(SCALE) --scale $(SCALE) --start $$start \
	  --cores $(CORES) --resumed $$resumed

# Every figure and table 1 again from results/$(SCALE)/summary.nc alone (the committed
# summaries of results/small and results/paper included): no simulation, seconds.
figures: $(STAMP)
	$(BIN)/incline figures results/$(SCALE)/summary.nc --outdir results/$(SCALE)/figures
	$(BIN)/incline table results/$(SCALE)/summary.nc --outdir results/$(SCALE)/figures

# Snakemake's HTML report of a finished run, results/$(SCALE)/report.html
report: $(STAMP)
	$(BIN)/snakemake --config scale=$(SCALE) --report results/$(SCALE)/report.html

# the tools installed above are required: a test that needs a missing one fails, not skips
test: $(STAMP)
	INCLINE_REQUIRE_LAMMPS=1 INCLINE_REQUIRE_SNAKEMAKE=1 $(BIN)/python -m pytest -q

bench: $(STAMP)
	for b in benchmarks/*.py; do $(BIN)/python $$b || exit 1; done

clean-results:
	rm -rf results/$(SCALE) logs/$(SCALE) .snakemake
