# The README's two commands. Each sets everything up first (third_party/install-deps is
# idempotent and incremental), so either works alone on a fresh clone.
.PHONY: setup demo test test-cpp test-python bench clean

setup:
	@third_party/install-deps

demo: setup
	.venv/bin/lisse demo -o gallery

test: setup
	@$(MAKE) --no-print-directory test-cpp
	@$(MAKE) --no-print-directory test-python

test-cpp:
	cmake --build build/dev
	ctest --test-dir build/dev --output-on-failure

test-python:
	.venv/bin/python -m pytest -q

bench: setup
	cmake -S . -B build/dev -DLISSE_BENCH=ON > /dev/null
	cmake --build build/dev --target osd_bench osd_tessellate_bench openmesh_bench cgal_bench implicit_phases
	@for b in benchmarks/bench_*.py; do echo "== $$b"; .venv/bin/python $$b || exit 1; done

clean:
	rm -rf build .venv gallery
