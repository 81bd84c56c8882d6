# One task runner for people and CI. `make test` is the README's test command and what .ci/run calls.
PYTHON ?= python3

.PHONY: install test lint rust-test python-test bench ffi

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

# The C library (target/release/libstrapdown.a, .so) and the C example (docs/embedding.md).
ffi:
	cargo build --release -p strapdown-ffi
	gcc -O2 -std=c11 -Wall -Wextra -I crates/strapdown-ffi/include examples/c/navigate.c \
		target/release/libstrapdown.a -lm -lpthread -ldl -o target/release/navigate
