#!/usr/bin/env bash
# Cross-checks against Python references, in a venv of their own:
#   tests/python/test_rgl_mitsuba.py — the RGL .bsdf reader vs Mitsuba 3's
#   `measured` plugin (pip package `mitsuba`, variant scalar_rgb).
# Usage: scripts/test_python.sh   (VENV=dir to choose where the venv lives)
set -euo pipefail
cd "$(dirname "$0")/.."
VENV="${VENV:-target/python-venv}"
if [ ! -x "$VENV/bin/python" ]; then
  python3 -m venv "$VENV"
fi
if ! "$VENV/bin/python" -c "import mitsuba" >/dev/null 2>&1; then
  "$VENV/bin/pip" install -q "mitsuba>=3.5,<4"
fi
cargo build --release --bin brdfkit --examples
"$VENV/bin/python" tests/python/test_rgl_mitsuba.py \
  target/release/brdfkit target/release/examples/rgl_write
