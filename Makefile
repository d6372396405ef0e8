# tubewrap: make figures (every figure under results/), make test (the whole test suite).
CARGO ?= cargo
BIN := target/release/tubewrap

.PHONY: all build test figures bench lint clean-results

all: build

build:
	$(CARGO) build --release --locked

# The whole test suite, release mode (unit, integration, CLI and doc tests).
test:
	$(CARGO) test --release --locked

# Every figure of the paper; each figure target writes results/<fig>/ (CSV, summary.json,
# SVG, PNG). The scene issues add their targets here.
FIGURES :=
figures: build $(FIGURES)
	@mkdir -p results
	@echo "figures: $(if $(FIGURES),$(FIGURES),none yet (the scenes arrive with the next issues))"

bench:
	$(CARGO) bench --locked

lint:
	$(CARGO) fmt --all -- --check
	$(CARGO) clippy --release --locked --all-targets -- -D warnings
