# The single entry point: `make demo`, `make test`, `make bench` build .venv on first use.
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
CORE := $(VENV)/.core-built
BUILD_DEPS = 'scikit-build-core>=0.10' 'nanobind>=2.4' 'pin>=3.0' 'cmeel-eigen>=3.4'
# hpp-centroidal-dynamics (a test peer) loads its shared libraries from cmeel.prefix/lib.
CMEEL_LIB = $(shell $(PY) -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')/cmeel.prefix/lib
RUN = LD_LIBRARY_PATH="$(CMEEL_LIB)$${LD_LIBRARY_PATH:+:$$LD_LIBRARY_PATH}" MUJOCO_GL=egl

.PHONY: venv system-deps demo test lint bench clean

venv: $(CORE)

$(STAMP): pyproject.toml
	@$(MAKE) --no-print-directory system-deps
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --upgrade pip
	# The CPU build of torch from local disk first, so nothing asks for a CUDA build.
	$(PY) -m pip install torch==2.13.0
	# The compiled core builds against the pin wheel installed here (its headers and
	# libraries), so without build isolation.
	$(PY) -m pip install $(BUILD_DEPS)
	# pycddlib-standalone comes as a source distribution only, and its isolated build
	# compiles without running Cython: build it with Cython installed here.
	$(PY) -m pip install 'cython>=3.0'
	$(PY) -m pip install --no-build-isolation 'pycddlib-standalone>=3.0'
	$(PY) -m pip install --no-build-isolation -e '.[all]'
	$(PY) -m pip install --no-deps pypoman==2.0.0
	touch $(STAMP) $(CORE)

# The compiled core again when its sources change (a C++ edit needs no new .venv); not
# right after the set-up above, which built it.
$(CORE): $(STAMP) CMakeLists.txt $(wildcard src/ik_core/*)
	@if [ -e $(CORE) ] && [ -z "$$(find CMakeLists.txt src/ik_core -newer $(CORE))" ]; then \
		touch $(CORE); \
	else \
		$(PY) -m pip install --no-build-isolation --no-deps -e . && touch $(CORE); \
	fi

# Mesa's EGL for headless MuJoCo rendering; Chromium for the viewer's browser test; a
# C++ compiler and CMake for the compiled IK-and-statics core.
system-deps:
	@if ldconfig -p | grep -q 'libEGL.so.1' && ls /usr/lib/*/dri/swrast_dri.so >/dev/null 2>&1 \
		&& command -v chromium >/dev/null && command -v c++ >/dev/null && command -v cmake >/dev/null; then \
		echo "system packages: libegl1, libgl1-mesa-dri, chromium, g++ and cmake present"; \
	elif [ "$$(id -u)" = 0 ]; then \
		apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libegl1 libgl1-mesa-dri chromium g++ cmake; \
	else \
		echo "Headless rendering, the viewer's test and the compiled core need: sudo apt-get install -y libegl1 libgl1-mesa-dri chromium g++ cmake"; \
	fi

# One BLAS thread: the demo's second core draws the video.
demo: $(CORE)
	$(RUN) OPENBLAS_NUM_THREADS=1 $(VENV)/bin/mc-gym demo

lint: $(CORE)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .
	$(VENV)/bin/mypy mc_gym

test: lint
	$(RUN) $(PY) -m pytest -q

# One BLAS thread: the goals are per core, and BLAS threads fight over two cores.
# The whole output (tables and progress) also goes to out/bench.log.
bench: $(CORE)
	mkdir -p out
	set -o pipefail; $(RUN) OPENBLAS_NUM_THREADS=1 $(PY) -m benchmarks 2>&1 | tee out/bench.log

clean:
	rm -rf $(VENV) build out .pytest_cache .mypy_cache .ruff_cache
