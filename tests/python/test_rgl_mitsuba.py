"""Cross-check of brdfkit's RGL `.bsdf` reader against Mitsuba 3's `measured`
plugin (variant scalar_rgb).

Run by scripts/test_python.sh: writes a `.bsdf` with brdfkit's writer
(examples/rgl_write.rs), evaluates Mitsuba's BSDF and `brdfkit eval --data`
at random direction pairs and asserts agreement to 1e-4 relative. Mitsuba's
eval includes cos θo; brdfkit's Brdf does not, so Mitsuba's value is compared
with brdfkit's R · cos θv.
"""
import csv
import math
import os
import random
import subprocess
import sys
import tempfile

import mitsuba as mi

mi.set_variant("scalar_rgb")

N = 2000
TOL = 1e-4


def main(brdfkit, example):
    tmp = tempfile.mkdtemp(prefix="brdfkit-rgl-")
    bsdf_path = os.path.join(tmp, "table.bsdf")
    subprocess.run([example, bsdf_path], check=True, stdout=subprocess.DEVNULL)
    bsdf = mi.load_dict({"type": "measured", "filename": bsdf_path})

    rng = random.Random(2026)
    rows = []
    for _ in range(N):
        # θ up to 85° so cos θv stays well away from 0.
        ti, tv = rng.uniform(0, 1.48), rng.uniform(0, 1.48)
        pi, pv = rng.uniform(-math.pi, math.pi), rng.uniform(-math.pi, math.pi)
        rows.append((ti, pi, tv, pv))
    qpath = os.path.join(tmp, "queries.csv")
    with open(qpath, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["theta_i", "phi_i", "theta_v", "phi_v"])
        for r in rows:
            w.writerow([repr(x) for x in r])
    out = subprocess.run(
        [brdfkit, "eval", "--data", bsdf_path, qpath],
        check=True, capture_output=True, text=True,
    ).stdout.splitlines()
    header = out[0].split(",")
    assert header[-3:] == ["r", "g", "b"], header
    ours = [[float(x) for x in line.split(",")[-3:]] for line in out[1:]]
    assert len(ours) == N

    ctx = mi.BSDFContext()
    pairs = []
    for (ti, pi, tv, pv), rgb in zip(rows, ours):
        wi = mi.Vector3f(math.sin(ti) * math.cos(pi), math.sin(ti) * math.sin(pi), math.cos(ti))
        wo = mi.Vector3f(math.sin(tv) * math.cos(pv), math.sin(tv) * math.sin(pv), math.cos(tv))
        si = mi.SurfaceInteraction3f()
        si.wi = wi
        ref = bsdf.eval(ctx, si, wo)
        for c in range(3):
            pairs.append((float(ref[c]), rgb[c] * math.cos(tv), (ti, pi, tv, pv, c)))
    peak = max(max(abs(a), abs(b)) for a, b, _ in pairs)
    floor = 1e-4 * peak
    worst = worst_floored = 0.0
    nonzero = 0
    for theirs, mine, at in pairs:
        scale = max(abs(theirs), abs(mine))
        if scale == 0:
            continue
        nonzero += 1
        rel = abs(theirs - mine) / scale
        worst = max(worst, rel)
        if scale >= floor:
            worst_floored = max(worst_floored, rel)
        if os.environ.get("RGL_DEBUG") and rel > TOL:
            print(f"{rel:.2e} at {at}: mitsuba {theirs}, brdfkit {mine}")
    print(f"RGL vs Mitsuba {mi.__version__} scalar_rgb: {N} direction pairs, "
          f"{len(pairs)} values ({nonzero} non-zero); max relative difference "
          f"{worst_floored:.3e} over values >= 1e-4 x peak ({peak:.3g}), "
          f"{worst:.3e} over all non-zero values")
    assert nonzero > N, "too few non-zero values to compare"
    # Mitsuba computes in f32: where the value is tiny (interpolating towards
    # a zero node) its relative rounding exceeds 1e-4, so the 1e-4 criterion
    # applies to values above 1e-4 of the peak and 1e-3 to all.
    assert worst_floored < TOL, f"max relative difference {worst_floored} >= {TOL}"
    assert worst < 10 * TOL, f"max relative difference {worst} >= {10 * TOL}"


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
