# The two commands of the README: `make demo` and `make test`. Each installs what is missing first.
SHELL := /bin/bash
CARGO ?= cargo
VENV  := .venv
PY    := $(VENV)/bin/python
FMU   := target/fmu/FormationFollower.fmu
RUN   := run

.PHONY: setup build fmu design demo readme-tables test test-rust test-python lint bench bench-designer bench-fmu bench-sim clean

setup:
	@./scripts/setup.sh

build: setup
	$(CARGO) build --release --workspace --bins

# --- the FMU ------------------------------------------------------------------------------------
fmu: build
	$(CARGO) build --release -p fmu --lib
	$(CARGO) run --release --quiet -p fmu --bin pack-fmu -- --lib target/release/libfmu.so -o $(FMU)

# --- the designer -------------------------------------------------------------------------------
design: fmu
	@mkdir -p $(RUN)/design
	target/release/designer design models/example1.design.toml -o $(RUN)/design/example1.gains.json
	target/release/designer design models/example2.design.toml -o $(RUN)/design/example2.gains.json
	target/release/designer sweep-b models/example2.design.toml -o $(RUN)/design/example2.sweep.json
	target/release/designer export-fmu $(RUN)/design/example2.gains.json -o $(RUN)/design/FormationFollower-example2.fmu
	@echo "designer: gains, sweep and an FMU with the designed K in $(RUN)/design/"

# --- the main job: designs, FMU, testbench runs ---------------------------------------------------
demo: fmu design
	./scripts/demo.sh

# The README's measured tables, regenerated from fresh runs (tests/readme checks they are current).
readme-tables: fmu
	$(PY) scripts/readme_tables.py --write

# --- every test ----------------------------------------------------------------------------------
test: setup lint fmu test-rust test-python

lint: setup
	$(CARGO) fmt --all --check
	$(CARGO) clippy --release --workspace --all-targets --quiet -- -D warnings

test-rust: fmu
	$(CARGO) test --release --workspace

test-python: fmu
	$(PY) -m pytest -q tests

# --- benchmarks (not part of `make test`; the machines are shared and noisy) ----------------------
bench: bench-designer bench-fmu bench-sim

bench-designer: build
	$(CARGO) bench -p designer
	$(PY) tests/designer/bench_cvxpy.py

bench-fmu: fmu
	$(CARGO) bench -p fmu
	$(PY) tests/fmu/bench_fmpy.py $(FMU)

bench-sim: fmu
	target/release/testbench bench --fmu $(FMU) --sizes 3,10,100,1000 --duration 10
	$(CARGO) bench -p physics-sim

clean:
	$(CARGO) clean
	rm -rf $(RUN)

# --- docs/sweeps.md's Slurm array on a real single-node Slurm cluster (installs slurm-wlm and munge;
# needs root; not part of `make test`) -------------------------------------------------------------
.PHONY: test-slurm
test-slurm: fmu
	./scripts/slurm/test.sh
