# tubewrap: make figures (every figure under results/), make test (the whole test suite).
CARGO ?= cargo
BIN := target/release/tubewrap

.PHONY: all build test figures convergence bench lint clean-results $(FIGURES)

all: build

build:
	$(CARGO) build --release --locked

# The whole test suite, release mode (unit, integration, CLI and doc tests).
test:
	$(CARGO) test --release --locked

# Every figure of the paper; each figure target writes results/<fig>/ (CSV, summary.json,
# SVG, PNG). The scene issues add their targets here.
FIGURES := fig1 fig2 fig3 fig4 fig5 fig6 fig7 chains constraints
figures: $(FIGURES)
	@echo "figures: $(FIGURES) written under results/"

# Each figure resumes from results/<fig>/checkpoint.jsonl if present; `make clean-results`
# starts over.
$(FIGURES): build
	$(BIN) figure $@ --out results/$@

# The speed/accuracy study (E against points and tolerance, time per solve, E∞ with error
# bars) for every scene: results/convergence/ (a few minutes; not part of `figures`).
convergence: build
	$(BIN) figure convergence --out results/convergence

bench:
	$(CARGO) bench --locked

lint:
	$(CARGO) fmt --all -- --check
	$(CARGO) clippy --release --locked --all-targets -- -D warnings

clean-results:
	find results -name checkpoint.jsonl -delete
