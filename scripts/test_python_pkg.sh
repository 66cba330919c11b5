#!/usr/bin/env bash
# The Python package (python/, PyO3 + maturin) built and tested in a venv of
# its own: pip install ./python[dask] pytest, then pytest python/tests
# (every function against the CLI, Dask on a 2-worker LocalCluster).
# Usage: scripts/test_python_pkg.sh   (VENV=dir to choose where the venv lives)
set -euo pipefail
cd "$(dirname "$0")/.."
VENV="${VENV:-.venv-ci}"
if [ ! -x "$VENV/bin/python" ]; then
  python3 -m venv "$VENV"
fi
"$VENV/bin/python" -m pip install -q --upgrade pip
# pip builds the extension with maturin from python/pyproject.toml.
"$VENV/bin/python" -m pip install -q "./python[dask]" pytest
# The CLI the tests compare against.
# --examples as well: the same feature set as `cargo test` (dev-dependencies
# unified), so after the Rust tests this reuses their build instead of a second one.
cargo build --release --bin brdfkit --examples
set +e
BRDFKIT_BIN="$PWD/target/release/brdfkit" "$VENV/bin/python" -m pytest -q python/tests
rc=$?
set -e
if [ "$rc" -eq 5 ]; then
  echo "test_python_pkg.sh: pytest collected no tests" >&2
  exit 1
fi
exit "$rc"
