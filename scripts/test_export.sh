#!/usr/bin/env bash
# Exports checked by the renderers' own code (issue 13), in a venv and a
# node prefix of their own:
#   tests/export/test_export.py — Mitsuba 3 (pip `mitsuba`, scalar_rgb) loads
#   every exported XML/dict and agrees with brdfkit's evaluation of the
#   export; the Khronos glTF validator (npm `gltf-validator`) finds no errors;
#   every .mtlx validates against MaterialX's standard libraries (pip
#   `materialx`).
# Usage: scripts/test_export.sh   (VENV=dir, NODE_PREFIX=dir to choose where
# the tools live)
set -euo pipefail
cd "$(dirname "$0")/.."
VENV="${VENV:-target/export-venv}"
NODE_PREFIX="${NODE_PREFIX:-target/export-node}"
if [ ! -x "$VENV/bin/python" ]; then
  python3 -m venv "$VENV"
fi
if ! "$VENV/bin/python" -c "import mitsuba, MaterialX, pytest" >/dev/null 2>&1; then
  "$VENV/bin/pip" install -q "mitsuba>=3.5,<4" "materialx>=1.39,<1.40" pytest
fi
if [ ! -d "$NODE_PREFIX/node_modules/gltf-validator" ]; then
  npm install --silent --prefix "$NODE_PREFIX" gltf-validator
fi
cargo build --release --bin brdfkit --examples
BRDFKIT=target/release/brdfkit \
EVAL_MATERIAL=target/release/examples/eval_material \
GLTF_VALIDATE=tests/export/validate_gltf.js \
NODE_PATH="$(cd "$NODE_PREFIX" && pwd)/node_modules" \
  "$VENV/bin/python" -m pytest -q tests/export
