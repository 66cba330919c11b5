#!/usr/bin/env bash
# The whole test suite — the README's test command, and what .ci/run calls
# after fmt and clippy. Each step installs what it needs itself (a venv of its
# own for Python, a local npm prefix, Debian's chromium):
#   1. the Rust tests (unit, integration, doctests);
#   2. the Python package (PyO3 + maturin) with pytest, Dask included;
#   3. the RGL reader against Mitsuba 3;
#   4. the exports against Mitsuba 3, the Khronos glTF validator and MaterialX;
#   5. `brdfkit view` in headless Chromium.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test --release
scripts/test_python_pkg.sh
scripts/test_python.sh
scripts/test_export.sh
scripts/test_browser.sh
