# EC-MAPS. The two commands of the README:
#   make demo   set up, build, and run the demo into out/
#   make test   set up, build, and run every test suite
# Each does its own setup on a fresh Debian 12 machine (as root).

VENV_PY := $(CURDIR)/.venv/bin/python
VENV313_PY := $(CURDIR)/.venv313/bin/python
VENV310_PY := $(CURDIR)/.venv310/bin/python
BUILD   := build
JOBS    ?= 2

.PHONY: all deps build test test-native test-python test-sanitize test-packaging test-blender fuzz test-fuzz demo bench clean

all: build

deps:
	bash scripts/install-deps.sh

# build/ecmaps/ (the package for CPython 3.11, PYTHONPATH=build), then what
# users install: a repaired wheel per CPython in build/dist/, the Blender 4.2+
# extension zip and the Blender 3.x legacy add-on zip (scripts/dist.py). The
# wheels link build/'s core (ECMAPS_CORE_DIR) instead of compiling it again.
VERSION := $(shell cat VERSION)
EXT_ZIP := $(CURDIR)/$(BUILD)/ecmaps-$(VERSION)-extension.zip
LEGACY_ZIP := $(CURDIR)/$(BUILD)/ecmaps-$(VERSION)-legacy.zip
build: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release -DECMAPS_TESTS=OFF -DPython_EXECUTABLE=$(VENV_PY) \
	      -DECMAPS_PYTHON_VERSION=3.11
	cmake --build $(BUILD) -j$(JOBS)
	$(VENV_PY) scripts/dist.py $(BUILD) --jobs $(JOBS) --core-dir $(BUILD) \
	      --python 3.10=$(VENV310_PY) --python 3.11=$(VENV_PY) --python 3.13=$(VENV313_PY)

# The C++ core alone, as a C++ user builds it: no Python and no pybind11 may be
# looked for (CMake is told to fail any such search). The GoogleTest suite,
# then a small program that uses the exported target ecmaps::core.
CORE_BUILD := build-core
test-native: deps
	cmake -S . -B $(CORE_BUILD) -DCMAKE_BUILD_TYPE=Release -DECMAPS_PYTHON=OFF -DECMAPS_BENCH=OFF \
	      -DCMAKE_DISABLE_FIND_PACKAGE_Python=ON -DCMAKE_DISABLE_FIND_PACKAGE_pybind11=ON
	cmake --build $(CORE_BUILD) -j$(JOBS)
	ctest --test-dir $(CORE_BUILD) --output-on-failure -j$(JOBS)
	cmake -S tests/cmake_consumer -B $(CORE_BUILD)/consumer -DCMAKE_BUILD_TYPE=Release -Decmaps_DIR=$(CURDIR)/$(CORE_BUILD)
	cmake --build $(CORE_BUILD)/consumer
	$(CORE_BUILD)/consumer/consumer

# pytest under the venv (numpy 1.26, as bpy 4.5 brings) and under Debian's
# /usr/bin/python3 (numpy 1.24, as inside Blender 3.4).
test-python: build
	PYTHONPATH=$(BUILD) $(VENV_PY) -m pytest tests/python -q
	PYTHONPATH=$(BUILD) /usr/bin/python3 -m pytest tests/python -q -p no:cacheprovider

# The GoogleTest suite and a pytest subset again, built with AddressSanitizer
# and UndefinedBehaviorSanitizer in build-asan/; any report fails the run.
SAN_ENV := ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
test-sanitize: deps
	cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DECMAPS_SANITIZE=ON -DECMAPS_BENCH=OFF \
	      -DPython_EXECUTABLE=$(VENV_PY)
	cmake --build build-asan -j$(JOBS)
	ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	      build-asan/ecmaps_tests
	LD_PRELOAD="$$(gcc -print-file-name=libasan.so) $$(gcc -print-file-name=libubsan.so)" $(SAN_ENV) \
	      PYTHONPATH=build-asan $(VENV_PY) -m pytest -q -p no:cacheprovider tests/python/test_api.py \
	      tests/python/test_validate.py tests/python/test_inverse_map.py tests/python/test_edge_classification.py \
	      tests/python/test_cli.py "tests/python/test_remesh.py::test_counts_watertight_and_topology"

# The add-on in real Blender, each installed into a fresh temporary profile as
# a user would and every operator driven (tests/blender/test_addon.py): the
# extension zip in bpy 5.2 LTS (CPython 3.13) and bpy 4.5 LTS (3.11); the
# legacy zip in Debian's Blender 3.4.1 and in bpy 4.5 (as a legacy add-on).
# test_install.py then proves, in each of the three, that the installed _core
# loads its OpenSubdiv and libgomp from the zip, never from the system, and
# runs the README's headless script and survives the zip installed again over
# the running add-on, and test_multires.py that Make Multires
# reproduces the original at its top level and keeps features sharp below.
# Last, under Xvfb in Blender 3.4, a GUI smoke test and redo / Repeat Last /
# undo / the modal job (wheel and Esc under it) in that window.
PROFILE = rm -rf $(BUILD)/profile-$(1) && mkdir -p $(BUILD)/profile-$(1) && \
	BLENDER_USER_SCRIPTS=$(CURDIR)/$(BUILD)/profile-$(1) BLENDER_USER_RESOURCES=$(CURDIR)/$(BUILD)/profile-$(1) \
	BLENDER_USER_EXTENSIONS=$(CURDIR)/$(BUILD)/profile-$(1)/extensions
BLENDER34 := blender -b --factory-startup --python-exit-code 1 --python
test-blender: build
	$(call PROFILE,52ext) $(VENV313_PY) tests/blender/test_addon.py -- $(EXT_ZIP) --extension
	$(call PROFILE,52inst) $(VENV313_PY) tests/blender/test_install.py -- $(EXT_ZIP) --extension
	$(call PROFILE,52mr) $(VENV313_PY) tests/blender/test_multires.py -- $(EXT_ZIP) --extension
	$(call PROFILE,45ext) $(VENV_PY) tests/blender/test_addon.py -- $(EXT_ZIP) --extension
	$(call PROFILE,45inst) $(VENV_PY) tests/blender/test_install.py -- $(EXT_ZIP) --extension
	$(call PROFILE,45) $(VENV_PY) tests/blender/test_addon.py -- $(LEGACY_ZIP)
	$(call PROFILE,45mr) $(VENV_PY) tests/blender/test_multires.py -- $(LEGACY_ZIP)
	$(call PROFILE,34) $(BLENDER34) tests/blender/test_addon.py -- $(LEGACY_ZIP)
	$(call PROFILE,34inst) $(BLENDER34) tests/blender/test_install.py -- $(LEGACY_ZIP)
	$(call PROFILE,34mr) $(BLENDER34) tests/blender/test_multires.py -- $(LEGACY_ZIP)
	bash tests/blender/gui_smoke.sh $(LEGACY_ZIP) $(CURDIR)/$(BUILD)/gui-smoke.png
	bash tests/blender/gui_redo.sh $(LEGACY_ZIP)

# What make build wrote, outside Blender: auditwheel show of each wheel, the
# zips' layout and manifest, and each wheel pip-installed and each of the
# legacy zip's cores imported and run by its CPython (3.10 too, which no
# Blender here runs), with the vendored libraries proven in use.
test-packaging: build
	$(VENV_PY) tests/packaging/test_dist.py $(BUILD) \
	      --python 3.10=$(VENV310_PY) --python 3.11=$(VENV_PY) --python 3.13=$(VENV313_PY)

# libFuzzer (clang, with ASan + UBSan) on the whole pipeline: bytes -> meshes,
# options and features; every invariant checked. make fuzz FUZZ_SECONDS=600.
FUZZ_SECONDS ?= 300
FUZZ_SEED ?= 0
build-fuzz/ecmaps_fuzz: deps $(wildcard native/src/*.cpp native/include/ecmaps/*.h native/fuzz/*.cpp)
	CC=clang CXX=clang++ cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DECMAPS_SANITIZE=ON \
	      -DECMAPS_FUZZ=ON -DECMAPS_TESTS=OFF -DECMAPS_BENCH=OFF -DECMAPS_PYTHON=OFF \
	      -DCMAKE_CXX_FLAGS=-fsanitize=fuzzer-no-link
	cmake --build build-fuzz -j$(JOBS) --target ecmaps_fuzz
fuzz: build-fuzz/ecmaps_fuzz
	rm -rf build-fuzz/corpus && cp -r native/fuzz/corpus build-fuzz/corpus
	build-fuzz/ecmaps_fuzz -max_total_time=$(FUZZ_SECONDS) -seed=$(FUZZ_SEED) -timeout=10 -rss_limit_mb=2048 \
	      -artifact_prefix=build-fuzz/ build-fuzz/corpus
# In make test the run is seeded, so that CI is reproducible.
test-fuzz:
	$(MAKE) fuzz FUZZ_SECONDS=60 FUZZ_SEED=1

test: test-native test-python test-sanitize test-packaging test-blender test-fuzz

# The CLI on a generated torus, fandisk and an open mesh, then the add-on in
# headless Blender 3.4 (Xvfb for the Workbench renders): out/demo.blend, OBJ
# files and PNG renders.
demo: build
	PYTHONPATH=$(BUILD) $(VENV_PY) scripts/demo.py out
	$(call PROFILE,demo) xvfb-run -a -s "-screen 0 1280x1024x24" blender -b --factory-startup \
	      --python-exit-code 1 --python scripts/blender_demo.py -- $(LEGACY_ZIP) $(CURDIR)/out

bench: build
	PYTHONPATH=$(BUILD) $(VENV_PY) scripts/bench_compare.py

clean:
	rm -rf $(BUILD) $(CORE_BUILD) build-asan build-fuzz out
