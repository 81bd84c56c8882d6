# One task runner for people and CI. `make test` is the README's test command and what .ci/run calls.
PYTHON ?= python3

.PHONY: install test lint rust-test python-test bench docs citation-check wheel-check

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

# The abi3 wheel as a user gets it: built by maturin, installed into a fresh venv with no Rust
# toolchain on PATH, `strapdown run paper` run from it (tests/wheel_check.py).
wheel-check:
	$(PYTHON) -m pip install --quiet "maturin>=1.9,<2"
	rm -rf target/wheel-check
	$(PYTHON) -m maturin build --release --out target/wheel-check
	$(PYTHON) tests/wheel_check.py target/wheel-check

# CITATION.cff validated against the Citation File Format schema by cffconvert, in a venv of its own
# (cffconvert 2 pins jsonschema 3, which should not replace the one in the test environment).
citation-check:
	$(PYTHON) -m venv target/cffconvert-venv
	target/cffconvert-venv/bin/python -m pip install --quiet "cffconvert>=2,<3"
	target/cffconvert-venv/bin/cffconvert --validate -i CITATION.cff

# The documentation site (Sphinx + numpydoc + MyST: docs/conf.py, docs/index.md, docs/api/) with
# every warning an error. Writes target/site/index.html.
docs:
	$(PYTHON) -m pip install --quiet ".[docs]"
	rm -rf target/site
	$(PYTHON) -m sphinx -b html -W --keep-going -q docs target/site
