#!/usr/bin/env bash
# brdfkit against the SciPy peer (../shared/bench) on the same 1M-sample Phong
# table, in one run: the fit alone (brdfkit's `seconds` vs SciPy's
# `wall_s_fit`) and the whole commands (load + fit + output), medians of 3.
#
#   scripts/bench_vs_scipy.sh [N] [NOISE]      # defaults: 1000000 0.02
#
# Needs python3 with numpy and scipy (python3 -m pip install numpy scipy).
set -euo pipefail
cd "$(dirname "$0")/.."
n=${1:-1000000}
noise=${2:-0.02}
peer=../shared/bench
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cargo build --release --quiet --bin brdfkit --examples
bin=target/release/brdfkit
python3 "$peer/gen_phong_samples.py" --n "$n" --rho-d 0.3 --rho-s 0.5 --f 50 --noise "$noise" \
  --seed 12345 --out "$tmp/p.csv" >/dev/null
for i in 1 2 3; do
  s=$(date +%s.%N); "$bin" fit "$tmp/p.csv" --model phong --json >"$tmp/b$i.json"; e=$(date +%s.%N)
  echo "$s $e" >"$tmp/bt$i"
  s=$(date +%s.%N); python3 "$peer/scipy_fit_phong.py" "$tmp/p.csv" --truth "$tmp/p.csv.truth.json" >"$tmp/s$i.json"; e=$(date +%s.%N)
  echo "$s $e" >"$tmp/st$i"
done
python3 - "$tmp" "$noise" <<'PY'
import json, statistics, sys
d = sys.argv[1]
def med(xs): return statistics.median(xs)
b = [json.load(open(f"{d}/b{i}.json")) for i in (1, 2, 3)]
s = [json.load(open(f"{d}/s{i}.json")) for i in (1, 2, 3)]
bw = [float(e) - float(st) for st, e in (open(f"{d}/bt{i}").read().split() for i in (1, 2, 3))]
sw = [float(e) - float(st) for st, e in (open(f"{d}/st{i}").read().split() for i in (1, 2, 3))]
bf, sf = med([r["seconds"] for r in b]), med([r["wall_s_fit"] for r in s])
print(f"samples: {s[0]['n']}, multiplicative noise: {sys.argv[2]}")
print(f"| | brdfkit | SciPy | ratio |")
print(f"|---|---:|---:|---:|")
print(f"| fit (median of 3, s) | {bf:.4f} | {sf:.4f} | {sf / bf:.1f}x |")
print(f"| whole command (median of 3, s) | {med(bw):.3f} | {med(sw):.3f} | {med(sw) / med(bw):.1f}x |")
print(f"| RMSE (1/sr) | {b[0]['error']['rmse']:.6e} | {s[0]['rmse']:.6e} | |")
for k in ("rho_d", "rho_s", "f"):
    print(f"| {k} | {b[0]['params'][k]:.8g} | {s[0]['params'][k]:.8g} | truth {s[0]['truth'][k]} |")
PY
