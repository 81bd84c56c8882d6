# One task runner for people and CI. `make test` is the README's test command and what .ci/run calls.
PYTHON ?= python3

.PHONY: install test lint rust-test python-test bench docs citation-check wheel-check browser ffi montecarlo-example fuzz gnu-time

install:
	$(PYTHON) -m pip install --quiet .

test:
	$(PYTHON) -m pip install --quiet ".[test]"
	$(MAKE) lint rust-test browser python-test docs citation-check wheel-check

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

# The abi3 wheel as a user gets it: built through the project's build backend (maturin after the
# C library the FMUs carry), installed into a fresh venv with no Rust toolchain on PATH,
# `strapdown run paper` and `strapdown export-fmu` run from it (tests/wheel_check.py).
wheel-check:
	rm -rf target/wheel-check
	$(PYTHON) -m pip wheel --quiet --no-deps --wheel-dir target/wheel-check .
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

# Debian's chromium and chromedriver for tests/test_report_browser.py: installed through apt when
# missing (as root, as on CI); quiet and idempotent. Not root: the browser tests skip, saying why.
browser:
	@if ! command -v chromium >/dev/null || ! command -v chromedriver >/dev/null; then \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
	    echo "make browser: installing chromium and chromium-driver"; \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq \
	      --no-install-recommends chromium chromium-driver >/dev/null; \
	  else \
	    echo "make browser: chromium or chromedriver missing and not root: browser tests skip"; \
	  fi; \
	fi

# The C library (target/release/libstrapdown.a, .so) and the C example (docs/embedding.md).
ffi:
	cargo build --release -p strapdown-ffi
	gcc -O2 -std=c11 -Wall -Wextra -I crates/strapdown-ffi/include examples/c/navigate.c \
		target/release/libstrapdown.a -lm -lpthread -ldl -o target/release/navigate

# The worked Monte Carlo example of docs/results/montecarlo (issue 14; minutes on 2 cores).
montecarlo-example:
	rm -rf /tmp/strapdown-montecarlo-example
	$(PYTHON) -m strapdown montecarlo docs/results/montecarlo/launch_budget.toml -o /tmp/strapdown-montecarlo-example --threads 2 --budget > /tmp/strapdown-montecarlo-console.txt && cat /tmp/strapdown-montecarlo-console.txt
	cp /tmp/strapdown-montecarlo-example/summary.json /tmp/strapdown-montecarlo-example/*.png docs/results/montecarlo/
	cp /tmp/strapdown-montecarlo-console.txt docs/results/montecarlo/console.txt

# Fuzz targets of the core (crates/strapdown-core/fuzz, cargo-fuzz on the nightly toolchain), each
# for FUZZ_SECONDS; not part of `make test`. Installs cargo-fuzz if it is missing. A target stops
# at its first finding (fuzz/artifacts/<target>/crash-*). On 2026-12-15 navigation_rates found,
# within seconds, W_z = -3.08e306 m/s^2 giving a NaN a_I unflagged (issue 12, defect 9; fixed by
# the radius ceiling MAX_RADIUS_M and the output-row check, regression test in computer.rs). After
# the fix, 60 s each: navigation_rates 983,946 runs (cov 215, ft 768), compensation_angles
# 465,027 runs (cov 466, ft 1958), no finding.
FUZZ_SECONDS ?= 60
FUZZ_TARGETS = navigation_rates compensation_angles

fuzz:
	cargo +nightly fuzz --version >/dev/null 2>&1 || cargo install --locked cargo-fuzz
	cd crates/strapdown-core && for target in $(FUZZ_TARGETS); do \
		cargo +nightly fuzz run $$target -- -max_total_time=$(FUZZ_SECONDS) || exit 1; \
	done

# GNU time (/usr/bin/time -v: peak RSS) for benchmarks/bench_memory.py, installed through apt when
# missing (as root); not part of `make test` (the memory figures are a benchmark, not a test).
gnu-time:
	@if [ ! -x /usr/bin/time ]; then \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq time >/dev/null; \
	  else \
	    echo "make gnu-time: /usr/bin/time missing and not root"; exit 1; \
	  fi; \
	fi
