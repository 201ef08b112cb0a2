# Conveniences over the README's two commands (scripts/demo.sh and
# scripts/test.sh, which need only bash: setup.sh installs make itself).
# Every target runs scripts/setup.sh first.
#   make demo   = scripts/demo.sh: install what is missing, build, run the main job
#   make test   = scripts/test.sh: install what is missing, build everything, run every test
#   make web    build the browser page and serve it on http://127.0.0.1:8080/
#   make bench  the benchmarks behind docs/BENCHMARKS.md (long)
JOBS ?= $(shell nproc)
BUILD ?= build

.PHONY: demo test build web bench setup clean

setup:
	@bash scripts/setup.sh

build: setup
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release > /dev/null
	@cmake --build $(BUILD) -j $(JOBS)

demo:
	@bash scripts/demo.sh

test:
	@bash scripts/test.sh

web: setup
	@bash scripts/build_web.sh && bash scripts/serve_web.sh

bench: build
	@bash scripts/bench_all.sh

clean:
	rm -rf $(BUILD)
