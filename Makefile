# The two commands of the README: `make demo` and `make test`. Each installs what is missing first.
SHELL := /bin/bash
CARGO ?= cargo
VENV  := .venv
PY    := $(VENV)/bin/python
FMU   := target/fmu/FormationFollower.fmu
# The follower's cdylib (crate formation-follower, crates/formation-follower) as cargo builds it and as packed.
FOLLOWER_LIB := target/release/libformation_follower.so
FMU_LIB      := target/fmu/libformation_follower.so
RUN   := run

WORLD := target/fmu/Example2.world.fmu
WORLD_LIB := target/fmu/libformation_world.so

.PHONY: setup build fmu fmu-cross fmu-all world design demo readme-tables test test-rust test-python test-platforms test-report lint bench bench-designer bench-fmu bench-sim bench-cosim bench-world clean

setup:
	@./scripts/setup.sh

build: setup
	$(CARGO) build --release --workspace --bins

# --- the FMU ------------------------------------------------------------------------------------
fmu: build
	$(CARGO) build --release -p formation-follower
	@mkdir -p target/fmu
	objcopy --strip-debug $(FOLLOWER_LIB) $(FMU_LIB)
	$(CARGO) run --release --quiet -p follower-model --bin pack-fmu -- --lib $(FMU_LIB) -o $(FMU)
	$(CARGO) run --release --quiet -p follower-model --bin pack-fmu -- --fmi 3 --lib x86_64-linux=$(FMU_LIB) -o target/fmu/FormationFollower-fmi3.fmu

# --- the FMU for every desktop (docs/platforms.md) -------------------------------------------------
# fmu-cross builds the follower's cdylib for x86_64/aarch64 Linux (glibc 2.17), x86_64 Windows and
# x86_64/arm64 macOS in one cargo-zigbuild invocation, stripped, into $(PLATFORMS_DIR)/<tuple>/
# (scripts/platforms.py holds the table); a machine without a target's standard library or a tool
# is told which, before anything is built. fmu-all packs them: the FMI 2.0 FMU (linux64, win64,
# darwin64: the universal dylib) and the FMI 3.0 one (every tuple), into a scratch folder first
# and moved into $(ALL_DIR) only when both packed: no half-packed FMU.
PLATFORMS_DIR := target/fmu/platforms
ALL_DIR       := target/fmu/all-platforms

fmu-cross: setup
	$(PY) scripts/platforms.py build $(PLATFORMS_DIR)

fmu-all: fmu fmu-cross
	rm -rf $(ALL_DIR).partial && mkdir -p $(ALL_DIR).partial
	$(CARGO) run --release --quiet -p follower-model --bin pack-fmu -- --fmi 2 \
	  $$($(PY) scripts/platforms.py pack-args 2 $(PLATFORMS_DIR)) -o $(ALL_DIR).partial/FormationFollower.fmu
	$(CARGO) run --release --quiet -p follower-model --bin pack-fmu -- --fmi 3 \
	  $$($(PY) scripts/platforms.py pack-args 3 $(PLATFORMS_DIR)) -o $(ALL_DIR).partial/FormationFollower-fmi3.fmu
	rm -rf $(ALL_DIR) && mv $(ALL_DIR).partial $(ALL_DIR)
	@echo "fmu-all: $(ALL_DIR)/FormationFollower.fmu (FMI 2.0) and FormationFollower-fmi3.fmu (FMI 3.0)"

# --- the world FMU (docs/world-fmu.md): Example 2's plant, reference and noise ------------------
# The cdylibs go into the FMUs without their debug information (the release profile keeps it for
# profiling): 44 MB -> 4.4 MB for the world.
world: fmu
	$(CARGO) build --release -p formation-world --lib
	objcopy --strip-debug target/release/libformation_world.so $(WORLD_LIB)
	target/release/testbench export-world models/example2.toml -o $(WORLD) --lib $(WORLD_LIB)

# --- the designer -------------------------------------------------------------------------------
design: fmu
	@mkdir -p $(RUN)/design
	target/release/designer design models/example1.design.toml -o $(RUN)/design/example1.gains.json
	target/release/designer design models/example2.design.toml -o $(RUN)/design/example2.gains.json
	target/release/designer sweep-b models/example2.design.toml -o $(RUN)/design/example2.sweep.json
	target/release/designer export-fmu $(RUN)/design/example2.gains.json --spec models/example2.design.toml -o $(RUN)/design/FormationFollower-example2.fmu
	@echo "designer: gains, sweep and an FMU with the designed K in $(RUN)/design/"

# --- the main job: designs, FMU, testbench runs ---------------------------------------------------
demo: fmu design world
	./scripts/demo.sh

# The README's measured tables, regenerated from fresh runs (tests/readme checks they are current).
readme-tables: fmu
	$(PY) scripts/readme_tables.py --write

# --- every test ----------------------------------------------------------------------------------
test: setup lint fmu test-rust test-python test-memcheck test-platforms test-docs test-report

lint: setup
	$(CARGO) fmt --all --check
	$(CARGO) clippy --release --workspace --all-targets --quiet -- -D warnings
	RUSTDOCFLAGS="-D warnings" $(CARGO) doc --release --no-deps --workspace --quiet

# `cargo test` builds a package's rlib, not its cdylib: the world's master tests load the
# libformation_world.so that `make world` builds, the fmu tests the libformation_follower.so that
# `make fmu` (a prerequisite of world) builds.
test-rust: world
	$(CARGO) test --release --workspace

test-python: fmu world
	WORLD_LIB=$(CURDIR)/$(WORLD_LIB) $(PY) -m pytest -q tests --ignore=tests/platforms --ignore=tests/report

# Every platform's binary where it runs: glibc <= 2.17 of the Linux ones, the C importer under
# wine64 (Windows) and qemu-aarch64 (Linux aarch64) with its trace bit for bit against the host's,
# the Mach-O dylibs' architectures and exports (tests/platforms; docs/platforms.md).
test-platforms: fmu fmu-all
	ALL_DIR=$(CURDIR)/$(ALL_DIR) \
	  $(PY) -m pytest -q tests/platforms

# The replay in report.html in headless Debian chromium through Playwright (no browser download,
# no network): Example 2, the designed platoon and a 1000-robot page's size and load time;
# screenshots to $(RUN)/screenshots/ (docs/testbench.md, "The replay").
test-report: fmu
	$(PY) -m pytest -q tests/report

# Every shell block of README.md and docs/*.md, run in scratch folders (docs/architecture.md).
.PHONY: test-docs
test-docs: fmu world
	DOC_RUNNER=1 $(PY) -m pytest -q tests/docs

# --- benchmarks (not part of `make test`; the machines are shared and noisy) ----------------------
bench: bench-designer bench-fmu bench-sim bench-cosim bench-world

bench-designer: build
	$(CARGO) bench -p designer
	$(PY) tests/designer/bench_cvxpy.py

bench-fmu: fmu
	$(CARGO) bench -p follower-model
	$(PY) tests/fmu/bench_fmpy.py $(FMU)

bench-sim: fmu
	target/release/testbench bench --fmu $(FMU) --sizes 3,10,100,1000 --duration 10
	$(CARGO) bench -p testbench --bench platoon --bench sweep

# Example 2's SSP in libcosim, fmpy (master loop, simulate_ssp) and the container FMU, beside
# testbench run in the same command (tests/ssp/bench_cosim.py).
bench-cosim: world
	WORLD_LIB=$(CURDIR)/$(WORLD_LIB) $(PY) tests/ssp/bench_cosim.py --repeat 3

# The world FMU + controller FMUs through the fmi crate against testbench run, per robot-step
# (Example 2 and the 100-robot platoon; crates/testbench/benches/world_fmu.rs).
bench-world: world
	$(CARGO) bench -p testbench --bench world_fmu

clean:
	$(CARGO) clean
	rm -rf $(RUN)

# --- docs/sweeps.md's Slurm array on a real single-node Slurm cluster (installs slurm-wlm and munge;
# needs root; not part of `make test`) -------------------------------------------------------------
.PHONY: test-slurm
test-slurm: fmu
	./scripts/slurm/test.sh

# --- robustness: fuzzed FMI call sequences and memcheck (issue 12) ---------------------------------
# `make fuzz-fmu` runs the randomized call-sequence test at 10^6 sequences (`make test` runs 10^4);
# FUZZ_SEED picks another seed. `make memcheck` runs the C importer and the FMU's Rust test
# binaries under valgrind; `test-memcheck` (the C importer alone) is part of `make test`.
FUZZ_CASES   ?= 1000000
FUZZ_SEED    ?= 0x0f0e2d3c4b5a6978
MEMCHECK_DIR := target/memcheck
VALGRIND     := valgrind --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite

.PHONY: fuzz-fmu memcheck memcheck-rust test-memcheck

fuzz-fmu:
	FMU_FUZZ_CASES=$(FUZZ_CASES) FMU_FUZZ_SEED=$(FUZZ_SEED) \
	  $(CARGO) test --release -p follower-model --test call_sequences -- --nocapture

# The packed FMU unzipped, crates/follower-model/tests/c/importer.c built with gcc, the misuse catalogue in C.
test-memcheck: fmu
	rm -rf $(MEMCHECK_DIR)/fmu && mkdir -p $(MEMCHECK_DIR)/fmu
	unzip -q -o $(FMU) -d $(MEMCHECK_DIR)/fmu
	gcc -std=gnu11 -O1 -g -Wall -Wextra -Werror -ffp-contract=off -o $(MEMCHECK_DIR)/importer crates/follower-model/tests/c/importer.c -ldl -lm
	$(VALGRIND) $(MEMCHECK_DIR)/importer "$(abspath $(MEMCHECK_DIR)/fmu)"

# Every test binary of the fmu crate (unit tests, fmi_import with its threads and FMU states,
# lifecycle at 200 cycles, registry, the randomized test at 300 sequences), each under valgrind.
memcheck-rust:
	@mkdir -p $(MEMCHECK_DIR)
	$(CARGO) build --release -p formation-follower
	$(CARGO) test --release -p follower-model --no-run 2>&1 | tee $(MEMCHECK_DIR)/build.log
	@set -e; for bin in $$(grep -o 'target/release/deps/[A-Za-z0-9_]*-[0-9a-f]*' $(MEMCHECK_DIR)/build.log | sort -u); do \
	  echo "== valgrind $$bin"; \
	  (cd fmu && FMU_FUZZ_CASES=300 FMU_LIFECYCLE_CYCLES=200 FMU_CDYLIB=$(CURDIR)/$(FOLLOWER_LIB) \
	    $(VALGRIND) $(CURDIR)/$$bin --test-threads=1 -q); \
	done

memcheck: test-memcheck memcheck-rust
