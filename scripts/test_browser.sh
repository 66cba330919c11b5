#!/usr/bin/env bash
# The browser test of `brdfkit view`: headless Chromium (Debian's package)
# driven by playwright-core (npm, installed into .ci/node), running
# tests/browser/view.test.mjs with node's test runner against the release
# binary. Skips (exit 0, with a message) only when Chromium cannot be
# installed.
set -euo pipefail
cd "$(dirname "$0")/.."

CHROMIUM=${CHROMIUM:-/usr/bin/chromium}
if [ ! -x "$CHROMIUM" ]; then
    if command -v apt-get >/dev/null 2>&1 &&
        { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium; } >/dev/null 2>&1 &&
        [ -x /usr/bin/chromium ]; then
        CHROMIUM=/usr/bin/chromium
    else
        echo "SKIP browser test: chromium is not installed and could not be installed with apt-get"
        exit 0
    fi
fi
if ! command -v node >/dev/null 2>&1; then
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq nodejs npm >/dev/null
fi
if [ ! -d .ci/node/node_modules/playwright-core ]; then
    npm install --prefix .ci/node --no-audit --no-fund --silent playwright-core@1.66.0
fi
# --examples as well: the same feature set as `cargo test` (dev-dependencies
# unified), so after the Rust tests this reuses their build instead of a second one.
cargo build --release --bin brdfkit --examples
CHROMIUM="$CHROMIUM" BRDFKIT_BIN="$PWD/target/release/brdfkit" \
    node --test tests/browser/view.test.mjs
