# One task runner for people and CI. `make test` is the README's test command and what .ci/run calls.
PYTHON ?= python3

.PHONY: install test lint rust-test python-test bench fuzz

install:
	$(PYTHON) -m pip install --quiet .

test:
	$(PYTHON) -m pip install --quiet ".[test]"
	$(MAKE) lint rust-test python-test

lint:
	cargo fmt --all -- --check
	cargo clippy --workspace --all-targets -- -D warnings
	$(PYTHON) -m ruff check .
	$(PYTHON) -m ruff format --check .
	$(PYTHON) -m mypy
	$(PYTHON) -m mypy.stubtest strapdown._core --allowlist tests/stubtest-allowlist.txt

rust-test:
	cargo test --workspace --exclude strapdown-py
	cargo build -p strapdown-core --no-default-features

python-test:
	$(PYTHON) -m pytest

bench:
	cargo bench -p strapdown-core
	for script in benchmarks/bench_*.py; do $(PYTHON) "$$script" || exit 1; done

# Fuzz targets of the core (crates/strapdown-core/fuzz, cargo-fuzz on the nightly toolchain), each
# for FUZZ_SECONDS; not part of `make test`. Installs cargo-fuzz if it is missing. A target stops
# at its first finding (fuzz/artifacts/<target>/crash-*). On 2026-12-15 both found, within seconds,
# non-finite outputs without a flag (issue 12, defect 9: W near 1e300 m/s^2 gives a NaN a_I
# unflagged): open.
FUZZ_SECONDS ?= 60
FUZZ_TARGETS = navigation_rates compensation_angles

fuzz:
	cargo +nightly fuzz --version >/dev/null 2>&1 || cargo install --locked cargo-fuzz
	cd crates/strapdown-core && for target in $(FUZZ_TARGETS); do \
		cargo +nightly fuzz run $$target -- -max_total_time=$(FUZZ_SECONDS) || exit 1; \
	done
