#!/usr/bin/env bash
# The project's one test command (README "Testing", what .ci/run runs):
#   1. the Rust suite, `cargo test --locked --workspace`: the renderer
#      crate's tests (python/ has no Rust tests: `test = false`); the
#      workspace so that the dependencies both crates share are built once,
#      with the features of both (the wheel below then compiles only PyO3,
#      numpy, the library with its features and the extension: 180 CPU
#      seconds instead of 370 or more over the crate's own, measured);
#   2. the Python package (python/) installed into a virtual environment
#      the way a user installs it (`pip install ./python`: maturin builds
#      the abi3 wheel), and its pytest suite (python/tests), which compares
#      its frames with the `curvipeel` command that step 1 built.
# Needs what the Rust suite needs (README "Quick start"), python3 with
# venv, and PyPI for numpy, pytest, matplotlib and maturin (the paper's
# data come from the data lookup, as for the Rust suite: never downloaded
# by CI, which sets CURVIPEEL_DATA_DIR).
set -euo pipefail
cd "$(dirname "$0")/.."
root="$PWD"

cargo test --locked --workspace

# 2. The wheel and pytest.

target="${CARGO_TARGET_DIR:-$root/target}"
export CURVIPEEL_CLI="$target/debug/curvipeel"
if [ ! -x "$CURVIPEEL_CLI" ]; then
  echo "scripts/test.sh: cargo test did not leave the command at $CURVIPEEL_CLI" >&2
  exit 1
fi

venv="$target/python-venv"
if [ ! -x "$venv/bin/python" ]; then
  "${PYTHON:-python3}" -m venv "$venv"
fi
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check \
  "numpy>=1.19" "pytest>=7" "matplotlib>=3.5"
# Built with the dev profile here: its dependencies are the ones step 1
# compiled (target/debug; dev and test build them alike), so only the
# library and the extension compile, at opt-level 1. A user's
# `pip install ./python` builds the release wheel; the bits are the same
# (no fast-math: the optimisation level does not change a float result,
# and the tests compare with the test profile's command).
MATURIN_PEP517_ARGS="--profile dev" "$venv/bin/python" -m pip install --quiet \
  --disable-pip-version-check --force-reinstall --no-deps ./python
# From the root, so that python/curvipeel (the sources, without the
# extension) does not shadow the installed package.
"$venv/bin/pytest" -p no:cacheprovider python/tests
