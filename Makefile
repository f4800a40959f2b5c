# The two commands a new user runs (see README.md): `make demo` and `make test`.
# Both install what is missing first (tools/setup.sh) and skip what is done.
SHELL := /bin/bash
.PHONY: setup demo test test-unit bench clean

setup:
	bash tools/setup.sh

demo: setup
	bash tools/demo.sh

test: setup
	bash tools/run_tests.sh

test-unit: setup
	bash tools/run_tests.sh test/unit

bench: setup
	source tools/env.sh && bench_planners --quick --out bench-out/planners

clean:
	rm -rf ws
