# qlk-cosim: every target creates .venv and installs what it needs when missing.
# Two levels: running the planner and the experiments needs the project alone (numpy,
# SUMO; planning uses the committed NNMPC weights, so no torch); tests, lint and bench
# add the dev tools and torch (the NNMPC training tests), as does nnmpc-train.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-run
DEV_STAMP := $(VENV)/.installed-dev
DEV_EXTRAS := dev,nnmpc,cluster
SCENARIO ?= sumo_scenarios/two_vehicles.sumocfg
SEED   ?= 0
ROLLOUTS ?= 8600
WORKERS ?=
STUDY_ARGS = $(if $(WORKERS),--workers $(WORKERS))

.PHONY: install install-dev run test lint format bench precompute network sweep sweep-quick interaction faults belief belief-full anytime rate roads roads-quick fast-stream reproduce nnmpc-train clean

$(VENV)/bin/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(STAMP): pyproject.toml | $(VENV)/bin/python
	$(BIN)/python -m pip install --quiet -e .
	@touch $(STAMP)

$(DEV_STAMP): pyproject.toml | $(VENV)/bin/python
	$(BIN)/python -m pip install --quiet -e ".[$(DEV_EXTRAS)]"
	@touch $(STAMP) $(DEV_STAMP)

install: $(STAMP)
install-dev: $(DEV_STAMP)

run: $(STAMP)
	$(BIN)/qlk-cosim run --scenario $(SCENARIO) --planner qlk --seed $(SEED) \
		--rollouts $(ROLLOUTS) --verbose --trace results/episodes/traces/run.csv --plot results/episodes/traces/run.png

# Over both cores (pytest-xdist); PYTEST_ARGS=... passes more options.
test: $(DEV_STAMP)
	$(BIN)/python -m pytest -n 2 --dist loadfile $(PYTEST_ARGS)

lint: $(DEV_STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/mypy

format: $(DEV_STAMP)
	$(BIN)/ruff check --fix .
	$(BIN)/ruff format .

bench: $(DEV_STAMP)
	$(BIN)/python -m bench

precompute: $(STAMP)
	$(BIN)/qlk-cosim precompute

clean:
	rm -rf $(VENV) .cache .pytest_cache

network: $(STAMP)
	cd sumo_scenarios && for c in *.netccfg; do ../$(BIN)/netconvert -c $$c || exit 1; done

# Protocols (configs/*.yaml; each writes into its study folder results/<study>/, whose
# README.md gives what it shows and its run time). Resumable:
# an interrupted target, run again, does only the missing runs. WORKERS=N overrides.
sweep: $(STAMP)
	$(BIN)/qlk-cosim sweep configs/table2.yaml $(STUDY_ARGS)

sweep-quick: $(STAMP)
	$(BIN)/qlk-cosim sweep configs/table2_quick.yaml $(STUDY_ARGS)

interaction: $(STAMP)
	$(BIN)/qlk-cosim sweep configs/interaction.yaml $(STUDY_ARGS)

faults: $(STAMP)
	$(BIN)/qlk-cosim sweep configs/faults.yaml $(STUDY_ARGS)

belief: $(STAMP)
	$(BIN)/qlk-cosim belief configs/belief.yaml $(STUDY_ARGS)

belief-full: $(STAMP)
	$(BIN)/qlk-cosim belief configs/belief_full.yaml $(STUDY_ARGS)

# results/anytime/: the compiled engine's curve, its largest budgets into the same runs
# file, then the tables from every row of it (each sweep alone tables only its own rows).
anytime: $(STAMP)
	$(BIN)/qlk-cosim anytime configs/anytime_compiled.yaml $(STUDY_ARGS)
	$(BIN)/qlk-cosim anytime configs/anytime_large.yaml $(STUDY_ARGS)
	$(BIN)/qlk-cosim report results/anytime/runs.csv --kind anytime

roads: $(STAMP)
	$(BIN)/qlk-cosim sweep configs/roads.yaml $(STUDY_ARGS)

roads-quick: $(STAMP)
	$(BIN)/qlk-cosim sweep configs/roads_quick.yaml $(STUDY_ARGS)

fast-stream: $(STAMP)
	$(BIN)/qlk-cosim sweep configs/fast_stream.yaml $(STUDY_ARGS)

rate: $(STAMP)
	$(BIN)/qlk-cosim sweep configs/rate.yaml $(STUDY_ARGS)

# Replay SAMPLE rows drawn from each protocol's committed runs file and check that the
# current code gives the same outcome columns (exit 1 naming a row and column that differ).
SAMPLE ?= 10
REPRODUCE_FILES := results/table2/runs.csv results/interaction/runs.csv results/faults/runs.csv \
	results/roads/runs.csv results/roads/fast_stream/runs.csv results/table1/runs_belief.csv
reproduce: $(STAMP)
	@status=0; for f in $(REPRODUCE_FILES); do echo "== $$f"; \
		$(BIN)/qlk-cosim replay $$f --sample $(SAMPLE) --sample-seed $(SEED) || status=1; \
	done; exit $$status

# NNMPC's predictor from tuning seeds (README, "Baselines"); the only target that trains.
nnmpc-train: $(DEV_STAMP)
	$(BIN)/qlk-cosim nnmpc-data --out .cache/nnmpc/data.csv --seeds 1000-1599
	$(BIN)/qlk-cosim nnmpc-train --data .cache/nnmpc/data.csv --out planner/nnmpc_weights.npz --seed 0
