# The two commands of the README: `make demo` and `make test`.
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: demo test bench examples clean

$(STAMP): pyproject.toml
	@echo "setting up $(VENV) (pip install -e '.[dev]'; its log: $(VENV)/install.log)..."
	python3 -m venv $(VENV)
	@$(PY) -m pip install -q --upgrade pip > $(VENV)/install.log 2>&1 || (cat $(VENV)/install.log; exit 1)
	@$(PY) -m pip install -q -e '.[dev]' >> $(VENV)/install.log 2>&1 || (cat $(VENV)/install.log; exit 1)
	@echo "compiling the planning kernels once (numba caches them)..."
	$(VENV)/bin/usvmission route charts/demo --from 21.83,112.663 --to 21.664787,112.753098 > /dev/null
	$(PY) -c "import usvmission.grid.landmarks as m; m.warm()"
	$(PY) -c "import numpy as np; from usvmission.routing.sailed import sailed_path; sailed_path(np.array([[0.0, 0.0], [100.0, 0.0]]))"
	touch $(STAMP)

# plan, write the mission files into out/paper/ (untracked) and fly them on the simulated boat
demo: $(STAMP)
	$(VENV)/bin/usvmission demo missions/paper.toml -o out/paper --speedup 2000

# regenerate the committed example files in missions/paper/ (deterministic but for the report's timings)
examples: $(STAMP)
	$(VENV)/bin/usvmission plan missions/paper.toml -o missions/paper

test: $(STAMP)
	$(PY) -m pytest -q -rs -n 4 --dist loadgroup --durations=40

bench: $(STAMP)
	for b in bench/bench_*.py; do $(PY) $$b || exit 1; done

clean:
	rm -rf $(VENV) .pytest_cache
