# tailwarp: `make install`, `make test`, `make train`.
# A fresh machine needs only python3 (3.10+): everything else goes into .venv.

PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.tailwarp-installed

# `make train`: a short run of the main job (rapid turning, stage 1, WidowX arm). On a CPU-only machine
# debug=short (64 worlds, 10 iterations, a minute or two); with an NVIDIA GPU 4096 worlds, 100 iterations.
HAS_GPU := $(shell nvidia-smi -L >/dev/null 2>&1 && echo yes)
ifeq ($(HAS_GPU),yes)
TRAIN_ARGS ?= device=cuda num_envs=4096 max_iterations=100
else
TRAIN_ARGS ?= debug=short
endif

.PHONY: install test train demo zoo-eval clean

install: $(STAMP)

# torch first and pinned: a bare `torch` requirement would pull a multi-GB CUDA build; pip takes 2.13.0
# from the machine's local wheel where there is one. Re-runs only when pyproject.toml changes.
$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install torch==2.13.0
	$(PY) -m pip install -e '.[test]'
	touch $(STAMP)

test: install
	$(PY) -m pytest -q

# `make demo`: the shipped policies (runs/zoo/) on the CPU: the paper's 135° turns at 3.0-4.5 m/s with
# and without the arm (push-out, trajectories figure), the aerial experiment for the three robots
# (metrics, CSV, figure), the balance experiment with and without the arm, walking through the pushes
# (survival map), and videos of the ViperX drop, of the bare robot's 135° turn at 4.5 m/s and of the
# WidowX robot walking through a 75 N·s push, into runs/demo/. About 5 minutes on 2 cores (4.5 measured).
demo: install
	$(PY) -m tailwarp mode=eval task=turn stage=2 device=cpu \
	  'checkpoint=[runs/zoo/turn-none,runs/zoo/turn-widowx]' out=runs/demo/turn
	$(PY) -m tailwarp mode=eval task=aerial device=cpu \
	  'checkpoint=[runs/zoo/aerial-none,runs/zoo/aerial-widowx,runs/zoo/aerial-viperx]' out=runs/demo/aerial
	$(PY) -m tailwarp mode=eval task=balance device=cpu \
	  'checkpoint=[runs/zoo/balance-none,runs/zoo/balance-widowx]' out=runs/demo/balance
	$(PY) -m tailwarp mode=play task=aerial robot=viperx device=cpu out=runs/demo/play
	$(PY) -m tailwarp mode=play task=turn robot=none stage=2 device=cpu out=runs/demo/play
	$(PY) -m tailwarp mode=play task=balance robot=widowx device=cpu out=runs/demo/play
	@echo "figures, metrics and videos: runs/demo/ (turn/, aerial/ and balance/: results.md and figures; play/aerial_viperx.mp4, play/turn_none.mp4, play/balance_widowx.mp4)"

# `make zoo-eval`: every evaluation behind README "Results" again, from runs/zoo/ (CPU: 34 minutes on 2 cores
# in session 22, two thirds of it beside a CI run).
zoo-eval: install
	PY=$(PY) bash scripts/eval_zoo.sh

train: install
	$(PY) -m tailwarp task=turn robot=widowx stage=1 $(TRAIN_ARGS)

clean:
	rm -rf $(VENV) .pytest_cache
