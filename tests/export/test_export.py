"""Exports checked by the renderers' own code (run by scripts/test_export.sh).

- Mitsuba 3 (scalar_rgb): every exported XML and dict loads, and its BSDF at
  2000 random direction pairs, divided by Mitsuba's cos(theta_o), equals
  brdfkit's evaluation of the export's equivalent material (from the
  sidecar report) to 1e-4 relative for GGX and 1 % for Beckmann (Mitsuba's
  Walter rational G1).
- glTF: the Khronos validator reports no errors for every .gltf.
- MaterialX: every .mtlx loads and doc.validate() passes with the standard
  data libraries imported.

Environment: BRDFKIT (the binary), EVAL_MATERIAL (examples/eval_material),
GLTF_VALIDATE (node script), NODE_PATH (node_modules holding gltf-validator).
"""

import json
import math
import os
import random
import subprocess
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

BRDFKIT = os.environ.get("BRDFKIT", "target/release/brdfkit")
EVAL_MATERIAL = os.environ.get("EVAL_MATERIAL", "target/release/examples/eval_material")
GLTF_VALIDATE = os.environ.get("GLTF_VALIDATE", "tests/export/validate_gltf.js")

# name -> (material JSON, relative tolerance against Mitsuba)
MATERIALS = {
    "ct_ggx_conductor": (
        {"model": "cook-torrance", "params": {
            "rho_d": [0.2, 0.3, 0.1], "rho_s": [0.5, 0.4, 0.6], "m": 0.2,
            "d": "ggx", "g": "smith", "fresnel": "conductor",
            "eta": [0.2, 0.9, 1.1], "k": [3.9, 2.4, 2.2]}},
        1e-4,
    ),
    "ct_ggx_rough_metal": (
        {"model": "cook-torrance", "params": {
            "rho_d": 0.0, "rho_s": 1.0, "m": 0.6,
            "d": "ggx", "g": "smith", "fresnel": "conductor", "eta": 0.2, "k": 3.0}},
        1e-4,
    ),
    "ct_beckmann_dielectric": (
        {"model": "cook-torrance", "params": {
            "rho_d": 0.3, "rho_s": 0.6, "m": 0.15,
            "d": "beckmann", "g": "smith", "fresnel": "dielectric", "eta": 1.5}},
        1e-2,
    ),
    "ct_schlick_vcavity": (
        {"model": "cook-torrance", "params": {
            "rho_d": [0.1, 0.2, 0.3], "rho_s": 0.5, "m": 0.3, "f0": 0.04}},
        1e-2,
    ),
    "ct_f0_one": (
        {"model": "cook-torrance", "params": {
            "rho_d": 0.0, "rho_s": 0.9, "m": 0.1, "d": "ggx", "g": "smith", "f0": 1.0}},
        1e-4,
    ),
    "ct_over_one": (
        {"model": "cook-torrance", "params": {
            "rho_d": 0.7, "rho_s": 0.6, "m": 0.25, "d": "ggx", "g": "smith",
            "fresnel": "conductor", "eta": 1.7, "k": 0.0}},
        1e-4,
    ),
    "lambert": ({"model": "lambert", "params": {"rho_d": [0.5, 0.2, 0.8]}}, 1e-4),
    "gltf": (
        {"model": "gltf", "params": {
            "base_color": [0.8, 0.3, 0.2], "metallic": 0.5, "roughness": 0.5}},
        None,  # via a fit: GGX or Beckmann, whichever fitted better
    ),
    "phong": (
        {"model": "phong", "params": {"rho_d": 0.3, "rho_s": 0.4, "f": 50}},
        None,
    ),
}

TARGETS = {"mitsuba": "xml", "gltf": "gltf", "materialx": "mtlx", "openpbr": "mtlx", "pbrt": "pbrt"}


@pytest.fixture(scope="session")
def exports(tmp_path_factory):
    """Every material exported to every target (and Mitsuba's dict form).

    The exports run as parallel processes: those that go through a fit
    (a Cook-Torrance or Phong material to glTF, MaterialX or OpenPBR) take
    seconds each and keep one core only partly busy.
    """
    d = tmp_path_factory.mktemp("exports")
    jobs = {}
    for name, (mat, _) in MATERIALS.items():
        src = d / f"{name}.json"
        src.write_text(json.dumps(mat))
        for target, ext in TARGETS.items():
            jobs[(name, target)] = (src, target, d / f"{name}.{target}.{ext}")
        jobs[(name, "mitsuba-dict")] = (src, "mitsuba", d / f"{name}.mitsuba-dict.json")

    def run(job):
        src, target, f = job
        r = subprocess.run([BRDFKIT, "export", str(src), "--to", target, "-o", str(f)],
                           capture_output=True, text=True)
        if r.returncode != 0:
            raise RuntimeError(f"brdfkit export {src.name} --to {target}: {r.stderr}")
        return f

    with ThreadPoolExecutor(max_workers=os.cpu_count() or 2) as pool:
        files = dict(zip(jobs, pool.map(run, jobs.values())))
    return files


def random_pairs(n, seed):
    rng = random.Random(seed)
    pairs = []
    for _ in range(n):
        # cosine-ish spread, away from the exact horizon (float32 in Mitsuba)
        ti, tv = math.acos(rng.uniform(0.05, 1.0)), math.acos(rng.uniform(0.05, 1.0))
        pairs.append((ti, rng.uniform(0, 2 * math.pi), tv, rng.uniform(0, 2 * math.pi)))
    return pairs


def brdfkit_values(report, pairs, tmp):
    q = tmp / "pairs.csv"
    q.write_text("theta_i,phi_i,theta_v,phi_v\n" + "\n".join(",".join(repr(x) for x in p) for p in pairs) + "\n")
    r = subprocess.run([EVAL_MATERIAL, str(report), str(q)], check=True, capture_output=True, text=True)
    return [[float(x) for x in line.split(",")] for line in r.stdout.strip().splitlines()[1:]]


def direction(theta, phi):
    return [math.sin(theta) * math.cos(phi), math.sin(theta) * math.sin(phi), math.cos(theta)]


def mitsuba_values(bsdf, pairs):
    import mitsuba as mi
    ctx = mi.BSDFContext()
    vals = []
    for ti, pi, tv, pv in pairs:
        si = mi.SurfaceInteraction3f()
        si.n = mi.Normal3f(0, 0, 1)
        si.sh_frame = mi.Frame3f(si.n)
        si.wi = mi.Vector3f(*direction(tv, pv))
        wo = mi.Vector3f(*direction(ti, pi))
        v = bsdf.eval(ctx, si, wo)
        cos_o = math.cos(ti)
        vals.append([v[0] / cos_o, v[1] / cos_o, v[2] / cos_o])
    return vals


@pytest.mark.parametrize("form", ["mitsuba", "mitsuba-dict"])
@pytest.mark.parametrize("name", list(MATERIALS))
def test_mitsuba_agrees_with_equivalent(exports, tmp_path, name, form):
    import mitsuba as mi
    mi.set_variant("scalar_rgb")
    f = exports[(name, form)]
    if form == "mitsuba":
        bsdf = mi.load_file(str(f))
    else:
        bsdf = mi.load_dict(json.loads(f.read_text()))
    report = Path(str(f) + ".export.json")
    rep = json.loads(report.read_text())
    tol = MATERIALS[name][1]
    if tol is None:
        eq = rep["equivalent"]
        d = eq.get("params", {}).get("d", "beckmann")
        tol = 1e-4 if (eq["model"] != "cook-torrance" or d == "ggx") else 1e-2
    pairs = random_pairs(2000, seed=sum(map(ord, name)))
    want = brdfkit_values(report, pairs, tmp_path)
    got = mitsuba_values(bsdf, pairs)
    peak = max(max(w) for w in want)
    worst = 0.0
    for p, g, w in zip(pairs, got, want):
        for c in range(3):
            # relative, with a floor of 1e-6 of the peak (float32 round-off of 0)
            rel = abs(g[c] - w[c]) / max(abs(w[c]), 1e-6 * peak)
            worst = max(worst, rel)
            assert rel <= tol, f"{name} {form} at {p} channel {c}: mitsuba {g[c]} vs brdfkit {w[c]}"
    print(f"{name} {form}: worst relative difference {worst:.2e} (tolerance {tol})")


@pytest.mark.parametrize("name", list(MATERIALS))
def test_gltf_validator_reports_no_errors(exports, name):
    f = exports[(name, "gltf")]
    r = subprocess.run(["node", GLTF_VALIDATE, str(f)], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    rep = json.loads(r.stdout)
    assert rep["issues"]["numErrors"] == 0, json.dumps(rep["issues"], indent=1)


@pytest.mark.parametrize("target", ["materialx", "openpbr"])
@pytest.mark.parametrize("name", list(MATERIALS))
def test_materialx_validates(exports, name, target):
    import MaterialX as mx
    f = exports[(name, target)]
    doc = mx.createDocument()
    mx.readFromXmlFile(doc, str(f))
    stdlib = mx.createDocument()
    mx.loadLibraries(mx.getDefaultDataLibraryFolders(), mx.getDefaultDataSearchPath(), stdlib)
    doc.importLibrary(stdlib)
    ok, msg = doc.validate()
    assert ok, msg
    node = "open_pbr_surface" if target == "openpbr" else "standard_surface"
    shaders = [n for n in doc.getNodes() if n.getCategory() == node]
    assert len(shaders) == 1
    nd = shaders[0].getNodeDef()
    assert nd is not None, f"{node} has no nodedef"
    # every written input is an input of the node definition
    for i in shaders[0].getInputs():
        assert nd.getActiveInput(i.getName()) is not None, f"{i.getName()} not in {nd.getName()}"
