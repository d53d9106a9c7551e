# qlk-cosim: every target creates .venv and installs the project when missing.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
SCENARIO ?= sumo_scenarios/two_vehicles.sumocfg
SEED   ?= 0
ROLLOUTS ?= 8600
WORKERS ?=
STUDY_ARGS = $(if $(WORKERS),--workers $(WORKERS))

.PHONY: install run test lint format bench precompute network sweep sweep-quick interaction faults belief belief-full anytime rate clean

$(STAMP): pyproject.toml
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[dev,nnmpc,cluster]"
	@touch $(STAMP)

install: $(STAMP)

run: $(STAMP)
	$(BIN)/qlk-cosim run --scenario $(SCENARIO) --planner qlk --seed $(SEED) \
		--rollouts $(ROLLOUTS) --verbose --trace results/traces/run.csv --plot results/traces/run.png

test: $(STAMP)
	$(BIN)/python -m pytest

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

format: $(STAMP)
	$(BIN)/ruff check --fix .
	$(BIN)/ruff format .

bench: $(STAMP)
	$(BIN)/python -m bench

precompute: $(STAMP)
	$(BIN)/qlk-cosim precompute

clean:
	rm -rf $(VENV) .cache .pytest_cache

network: $(STAMP)
	cd sumo_scenarios && ../$(BIN)/netconvert -c road.netccfg && ../$(BIN)/netconvert -c narrow_bend.netccfg

# Protocols (configs/*.yaml; outputs and durations in results/README.md). Resumable:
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

anytime: $(STAMP)
	$(BIN)/qlk-cosim anytime configs/anytime.yaml $(STUDY_ARGS)

rate: $(STAMP)
	$(BIN)/qlk-cosim sweep configs/rate.yaml $(STUDY_ARGS)
