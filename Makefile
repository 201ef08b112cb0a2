# The two commands of the README, and a few conveniences. Every target runs
# scripts/setup.sh first, so a fresh Debian 12 machine needs nothing else.
#   make demo   install what is missing, build, run the main job on a built-in part
#   make test   install what is missing, build everything, run every test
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

demo: build
	@sh scripts/demo_gmsh.sh $(BUILD)

test: setup
	@bash scripts/test_all.sh

web: setup
	@bash scripts/build_web.sh && bash scripts/serve_web.sh

bench: build
	@bash scripts/bench_all.sh

clean:
	rm -rf $(BUILD)
