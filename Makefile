# One task runner for people and CI. `make test` is the README's test command and what .ci/run calls.
PYTHON ?= python3

.PHONY: install test lint rust-test python-test bench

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

# The worked Monte Carlo example of docs/results/montecarlo (issue 14; minutes on 2 cores).
montecarlo-example:
	rm -rf /tmp/strapdown-montecarlo-example
	$(PYTHON) -m strapdown montecarlo docs/results/montecarlo/launch_budget.toml -o /tmp/strapdown-montecarlo-example --workers 2 --budget
	cp /tmp/strapdown-montecarlo-example/summary.json /tmp/strapdown-montecarlo-example/*.png docs/results/montecarlo/
