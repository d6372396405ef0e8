# tubewrap: make figures (every figure under results/), make test (the whole test suite).
CARGO ?= cargo
BIN := target/release/tubewrap

.PHONY: all build test python-test figures convergence phases necks tension particles curvature bench speed scaling lint clean-results $(FIGURES)

all: build

build:
	$(CARGO) build --release --locked

# The whole test suite, release mode (unit, integration, CLI and doc tests), then the
# Python package's.
test:
	$(CARGO) test --release --locked
	$(MAKE) python-test

# The Python package (python/): built with maturin into a virtual environment under
# target/ (pip fetches maturin, pytest, numpy, pandas and matplotlib when missing) and
# tested with pytest against the CLI built from the same sources.
PYTHON ?= python3
PYENV := target/pyenv
python-test: build
	@test -x $(PYENV)/bin/python || $(PYTHON) -m venv $(PYENV)
	$(PYENV)/bin/python -m pip install -q --disable-pip-version-check maturin pytest numpy pandas matplotlib
	$(PYENV)/bin/python -m pip install -q --disable-pip-version-check --force-reinstall --no-deps ./python
	TUBEWRAP_BIN=$(abspath $(BIN)) $(PYENV)/bin/python -m pytest -q -p no:cacheprovider python/tests

# Every figure of the paper, each from its config configs/<fig>.toml into results/<fig>/
# (panels as SVG and PNG beside their data, sweep tables, README with captions and the data
# dictionary); then results/README.md gathers the folders' READMEs.
FIGURES := fig1 fig2 fig3 fig4 fig5 fig6 fig7 chains constraints
figures: $(FIGURES)
	$(BIN) index results
	@echo "figures: $(FIGURES) written under results/"

# Each figure resumes from the checkpoints under results/<fig>/ if present; `make
# clean-results` starts over.
$(FIGURES): build
	$(BIN) figure configs/$@.toml --out results/$@

# The speed/accuracy study (E against points and tolerance, time per solve, E∞ with error
# bars) for every scene: results/convergence/ (a few minutes; not part of `figures`).
convergence: build
	$(BIN) figure configs/convergence.toml --out results/convergence

# The wrapping phase diagram over (log ρ, u) on 24 ρ with its transition lines bracketed to
# 1e-3 and the ΔE map of tubes: results/phases/ (about 2.1 minutes; not part of `figures`).
phases: build
	$(BIN) figure configs/phases.toml --out results/phases
	$(BIN) index results

# Where the tube's gain vanishes for tight necks, over (ρ, t): results/necks/ (about 2
# minutes; not part of `figures`).
necks: build
	$(BIN) figure configs/necks.toml --out results/necks
	$(BIN) index results

# Membrane tension: E_1p and x against u on both branches, the (σ̃, u) wrapping diagrams at
# ρ = 0.01 and 0.1 with their contact limit, and ΔE and the tube's L under tension:
# results/tension/ (about 2.3 minutes; not part of `figures`).
tension: build
	$(BIN) figure configs/tension.toml --out results/tension
	$(BIN) index results

# Prolate and charged particles: E_1p, E_tube and ΔE against u for spheroids of aspect 1.5
# and 2, ΔE at u = 3 against the aspect, a tube's L and contact multiplier against a pair
# repulsion, the (α, u) wrapping diagrams, 3D views: results/particles/ (about 75 s; not part
# of `figures`).
particles: build
	$(BIN) figure configs/particles.toml --out results/particles
	$(BIN) index results

# Spontaneous curvature: ΔE against u at ρ = 0.1 and 0.01 for m̃ = −0.5 … 0.5, the
# single particle's (m̃, u) wrapping diagrams and the (m̃, u) phase diagrams with the map of
# ΔE: results/curvature/ (about 5 minutes; not part of `figures`).
curvature: build
	$(BIN) figure configs/curvature.toml --out results/curvature
	$(BIN) index results

bench:
	$(CARGO) bench --locked

# The README's speed table: each row of it as a criterion benchmark, then the table printed
# beside its baseline, a single state's cost against the number of points, and issue 36's
# slow cases beside their times at f7cf648 (≈ 5 min).
speed:
	$(CARGO) bench --locked --bench speed

# How the cost grows: time against points (250 … 16000), a 16-branch sweep on 1 and 2
# threads, and the makespan its branch times predict on more cores and job-array shards
# (results/scaling/*.csv, tabled in docs/speed.md).
scaling:
	$(CARGO) bench --locked --bench scaling

lint:
	$(CARGO) fmt --all -- --check
	$(CARGO) clippy --release --locked --workspace --all-targets -- -D warnings
	RUSTDOCFLAGS="-D warnings" $(CARGO) doc --no-deps --locked

clean-results:
	find results -name checkpoint.jsonl -delete
