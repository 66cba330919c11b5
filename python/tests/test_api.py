"""Each function of the Python package against the CLI on the same file:
same parameters to 1e-12, same values, same errors for bad input."""

import json
import pickle
import threading
import time

import numpy as np
import pytest

import brdfkit
from conftest import same_numbers, without_timing


def read_csv(path):
    """The CSV read with numpy (independently of brdfkit's reader)."""
    with open(path) as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {h: data[:, i] for i, h in enumerate(header)}


def test_load_gives_the_file_columns(tables):
    for name in ("phong", "ct_rgb"):
        cols = read_csv(tables[name])
        a = brdfkit.load(tables[name]).to_arrays()
        for k in ("theta_i", "phi_i", "theta_v", "phi_v"):
            np.testing.assert_array_equal(a[k], cols[k])
        if "rgb" in a:
            np.testing.assert_array_equal(a["rgb"], np.stack([cols["r"], cols["g"], cols["b"]], 1))
        else:
            np.testing.assert_array_equal(a["value"], cols["value"])
        np.testing.assert_array_equal(a["weight"], cols.get("weight", np.ones(len(cols["theta_i"]))))


@pytest.mark.parametrize("model", ["lambert", "phong", "cook-torrance"])
@pytest.mark.parametrize("table", ["phong", "ct_rgb", "noisy"])
def test_fit_to_dict_is_fit_json(cli, tables, model, table):
    want = cli.json("fit", tables[table], "--model", model, "--json")
    got = brdfkit.fit(tables[table], model).to_dict()
    assert got.keys() == want.keys()
    same_numbers(without_timing(got), without_timing(want))
    # The same table given as arrays fits the same.
    s = brdfkit.load(tables[table])
    same_numbers(without_timing(brdfkit.fit(s, model).to_dict()), without_timing(want))


def test_fit_options_match_the_cli(cli, tables):
    f = tables["noisy"]
    want = cli.json("fit", f, "--model", "phong", "--metric", "cosine", "--max-theta", "70",
                    "--fix", "lobe=halfway", "--solver", "nelder-mead", "--json")
    got = brdfkit.fit(f, "phong", metric="cosine", max_theta_deg=70, fix={"lobe": "halfway"},
                      solver="nelder-mead").to_dict()
    same_numbers(without_timing(got), without_timing(want))
    got2 = brdfkit.fit(f, "phong", metric="cosine", max_theta_deg=70, fix="lobe=halfway",
                       solver="nelder-mead").to_dict()
    same_numbers(without_timing(got2), without_timing(want))
    want = cli.json("fit", f, "--model", "cook-torrance", "--fix", "f0=0.04,d=ggx", "--json")
    got = brdfkit.fit(f, "cook-torrance", fix={"f0": 0.04, "d": "ggx"}).to_dict()
    same_numbers(without_timing(got), without_timing(want))


def queries(tmp_path, n=200, below=True):
    rng = np.random.default_rng(11)
    ti = rng.uniform(0, np.pi / 2, n)
    tv = rng.uniform(0, np.pi / 2, n)
    if below:
        ti[:5] = [0.0, np.pi / 2, 2.0, np.pi, 1.0]
    pi = rng.uniform(0, 2 * np.pi, n)
    pv = rng.uniform(0, 2 * np.pi, n)
    path = tmp_path / "q.csv"
    with open(path, "w") as f:
        f.write("theta_i,phi_i,theta_v,phi_v\n")
        for row in zip(ti, pi, tv, pv):
            f.write(",".join(repr(float(x)) for x in row) + "\n")
    return path, ti, pi, tv, pv


@pytest.mark.parametrize("model,params,kw", [
    ("phong", "rho_d=0.3,rho_s=0.5,f=50", dict(rho_d=0.3, rho_s=0.5, f=50)),
    ("phong", "rho_d=0.1:0.2:0.3,rho_s=0.5,f=500,lobe=halfway",
     dict(rho_d=(0.1, 0.2, 0.3), rho_s=0.5, f=500, lobe="halfway")),
    ("cook-torrance", "rho_d=0.1,rho_s=0.6:0.5:0.4,m=0.2,f0=0.04,d=ggx,g=smith",
     dict(rho_d=0.1, rho_s=[0.6, 0.5, 0.4], m=0.2, f0=0.04, d="ggx", g="smith")),
    ("lambert", "rho_d=0.5", dict(rho_d=0.5)),
])
def test_material_eval_is_cli_eval(cli, tmp_path, model, params, kw):
    q, ti, pi, tv, pv = queries(tmp_path)
    out = cli.run("eval", "--model", model, "--params", params, q).stdout
    cols = read_csv_text(out)
    m = brdfkit.Material(model, **kw)
    r = m.eval(ti, pi, tv, pv)
    if "r" in cols:
        assert r.shape == (len(ti), 3) and m.is_rgb
        want = np.stack([cols["r"], cols["g"], cols["b"]], 1)
    else:
        assert r.shape == (len(ti),)
        want = cols["value"]
    np.testing.assert_allclose(r, want, rtol=1e-12, atol=1e-300)
    assert np.all(r[2:4] == 0.0), "below the horizon: exactly 0"
    # The material round-trips through JSON and pickle.
    for m2 in (brdfkit.Material.from_json(m.to_json()), pickle.loads(pickle.dumps(m))):
        np.testing.assert_array_equal(m2.eval(ti, pi, tv, pv), r)


def read_csv_text(text):
    lines = text.strip().splitlines()
    header = lines[0].split(",")
    data = np.array([[float(x) for x in l.split(",")] for l in lines[1:]])
    return {h: data[:, i] for i, h in enumerate(header)}


def test_material_from_a_fit_report_evaluates_as_cli_eval_material(cli, tables, tmp_path):
    j = cli.run("fit", tables["ct_rgb"], "--model", "cook-torrance", "--json").stdout
    mat = json.loads(j)["material"]
    text = ",".join(f"{k}={':'.join(map(repr, v)) if isinstance(v, list) else v}"
                    for k, v in mat["params"].items())
    q, ti, pi, tv, pv = queries(tmp_path)
    cols = read_csv_text(cli.run("eval", "--model", mat["model"], "--params", text, q).stdout)
    m = brdfkit.Material.from_json(j)
    np.testing.assert_allclose(m.eval(ti, pi, tv, pv),
                               np.stack([cols["r"], cols["g"], cols["b"]], 1), rtol=1e-12)
    # The report's .material is the same material.
    r = brdfkit.fit(tables["ct_rgb"], "cook-torrance")
    same_numbers(r.material.to_dict(), json.loads(j)["material"])


def test_eval_lambda_and_scalars(tmp_path):
    m = brdfkit.Material("phong", rho_d=(0.1, 0.2, 0.3), rho_s=0.5, f=20)
    _, ti, pi, tv, pv = queries(tmp_path, 50, below=False)
    rgb = m.eval(ti, pi, tv, pv)
    for c, lam in enumerate(brdfkit.RGB_WAVELENGTHS_NM):
        np.testing.assert_array_equal(m.eval(ti, pi, tv, pv, lambda_nm=lam), rgb[:, c])
        np.testing.assert_array_equal(m.eval(ti, pi, tv, pv, lambda_nm=np.full(50, lam)), rgb[:, c])
    one = m.eval(0.3, 0.0, 0.3, np.pi, lambda_nm=550.0)
    assert one.shape == (1,)
    np.testing.assert_array_equal(m.eval(np.full(4, 0.3), 0.0, 0.3, np.pi, lambda_nm=550.0), np.repeat(one, 4))


def test_compare_is_compare_json(cli, tables, tmp_path):
    f = tables["phong"]
    want = cli.json("compare", f, "--models", "lambert,phong", "--solvers", "brent,nelder-mead",
                    "-o", tmp_path / "rep", "--size", "8", "--quiet", "--json")["fits"]
    got = [r.to_dict() for r in brdfkit.compare(f, ["lambert", "phong"])]
    assert [g["model"] for g in got] == [w["model"] for w in want]
    for g, w in zip(got, want):
        same_numbers(without_timing(g), without_timing(w))
    # The default model list is the CLI's.
    want = cli.json("compare", f, "-o", tmp_path / "rep2", "--size", "8", "--quiet", "--json")["fits"]
    got = [r.to_dict() for r in brdfkit.compare(f)]
    assert [g["model"] for g in got] == [w["model"] for w in want]


def test_synth_is_cli_synth(cli, tmp_path):
    p = cli.synth(tmp_path / "s.csv", "cook-torrance", "rho_d=0.1:0.2:0.3,rho_s=0.5,m=0.2,f0=0.04",
                  777, 9, "--scheme", "gonio", "--noise", "0.02")
    m = brdfkit.Material("cook-torrance", rho_d=(0.1, 0.2, 0.3), rho_s=0.5, m=0.2, f0=0.04)
    s = brdfkit.synth(m, samples=777, scheme="gonio", noise=0.02, seed=9)
    a, b = s.to_arrays(), brdfkit.load(p).to_arrays()
    assert a.keys() == b.keys()
    for k in a:
        np.testing.assert_array_equal(a[k], b[k])


def test_fit_many_equals_one_fit_at_a_time_in_input_major_order(tables):
    inputs = [tables["phong"], brdfkit.load(tables["ct_rgb"]), tables["noisy"]]
    models = ["lambert", "phong", "cook-torrance"]
    out = brdfkit.fit_many(inputs, models, metric="cosine")
    assert len(out) == 9
    for i, x in enumerate(inputs):
        for j, m in enumerate(models):
            one = brdfkit.fit(x, m, metric="cosine").to_dict()
            same_numbers(without_timing(out[i * 3 + j].to_dict()), without_timing(one), tol=0)


def test_fit_many_records_a_bad_input_and_goes_on(tables, tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("theta_i,phi_i,theta_v,phi_v,value\n0.1,0,0.2,3,nan\n")
    out = brdfkit.fit_many([tables["phong"], bad, tmp_path / "missing.csv"], ["phong"], errors="return")
    assert isinstance(out[0], brdfkit.FitReport)
    assert isinstance(out[1], brdfkit.ParseError) and isinstance(out[1], ValueError)
    assert isinstance(out[2], brdfkit.BrdfkitOSError) and isinstance(out[2], OSError)
    with pytest.raises(brdfkit.ParseError):
        brdfkit.fit_many([tables["phong"], bad], ["phong"])


def cli_error(cli, *args):
    p = cli.run(*args, check=False)
    assert p.returncode in (1, 2)
    return p.stderr.strip().removeprefix("error: ")


@pytest.mark.parametrize("content,exc", [
    ("theta_i,phi_i,theta_v,phi_v,value\n0.1,0,0.2,3,-1\n", brdfkit.ParseError),
    ("theta_i,phi_i,theta_v,phi_v,value\n0.1,0,2.2,3,1\n", brdfkit.ParseError),
    ("theta_i,phi_i,theta_v,phi_v,value\n0.1,0,0.2,x,1\n", brdfkit.ParseError),
    ("theta_i,phi_i,theta_v,phi_v,wat\n0.1,0,0.2,3,1\n", brdfkit.ParseError),
    ("theta_i,phi_i,theta_v,phi_v,value\n", brdfkit.ParseError),
])
def test_bad_files_raise_the_cli_message(cli, tmp_path, content, exc):
    f = tmp_path / "bad.csv"
    f.write_text(content)
    msg = cli_error(cli, "fit", f, "--model", "phong")
    with pytest.raises(exc) as e:
        brdfkit.load(f)
    assert str(e.value) == msg
    with pytest.raises(exc) as e:
        brdfkit.fit(f, "phong")
    assert str(e.value) == msg


def test_missing_file_is_an_oserror_with_the_cli_message(cli, tmp_path):
    f = tmp_path / "nope.csv"
    msg = cli_error(cli, "fit", f, "--model", "phong")
    with pytest.raises(OSError) as e:
        brdfkit.load(f)
    assert isinstance(e.value, brdfkit.BrdfkitOSError)
    assert str(e.value) == msg


@pytest.mark.parametrize("kw,cli_args", [
    (dict(model="phong", fix={"f": 0}), ["--model", "phong", "--fix", "f=0"]),
    (dict(model="phong", fix="rho_D=0.3"), ["--model", "phong", "--fix", "rho_D=0.3"]),
    (dict(model="blinn"), ["--model", "blinn"]),
    (dict(model="phong", metric="l3"), ["--model", "phong", "--metric", "l3"]),
    (dict(model="phong", solver="newton"), ["--model", "phong", "--solver", "newton"]),
    (dict(model="lambert", fix={"f": 50}), ["--model", "lambert", "--fix", "f=50"]),
])
def test_bad_settings_raise_the_cli_message(cli, tables, kw, cli_args):
    msg = cli_error(cli, "fit", tables["phong"], *cli_args)
    with pytest.raises(brdfkit.ParamError) as e:
        brdfkit.fit(tables["phong"], **kw)
    assert isinstance(e.value, ValueError)
    assert str(e.value) in msg


def test_bad_material_params_raise_the_cli_message(cli, tmp_path):
    q, *_ = queries(tmp_path, 3, below=False)
    msg = cli_error(cli, "eval", "--model", "phong", "--params", "rho_d=0.3,rho_s=0.5", q)
    with pytest.raises(brdfkit.ParamError) as e:
        brdfkit.Material("phong", rho_d=0.3, rho_s=0.5)
    assert str(e.value) in msg
    with pytest.raises(brdfkit.ParamError):
        brdfkit.Material("phong", rho_d=0.3, rho_s=0.5, f=(1, 2))
    with pytest.raises(brdfkit.ParamError):
        brdfkit.Material("phong", rho_d=True, rho_s=0.5, f=3)


N = 5
GOOD = dict(theta_i=np.full(N, 0.3), phi_i=np.zeros(N), theta_v=np.full(N, 0.4), phi_v=np.full(N, 3.0))


@pytest.mark.parametrize("change,needle", [
    (dict(phi_i=np.zeros(4)), "phi_i has 4 elements where theta_i has 5"),
    (dict(theta_v=np.array([0.1, 0.2, np.nan, 0.3, 0.4])), "theta_v[2]"),
    (dict(theta_i=np.array([0.1, 0.2, 0.3, 1.7, 0.4])), "theta_i[3] = 1.7"),
    (dict(phi_v=np.array([0, 0, 0, 0, np.inf])), "phi_v[4]"),
    (dict(values=np.array([1, 1, -1, 1, 1.0])), "values[2]"),
    (dict(values=np.array([1, 1, 1, 1, np.nan])), "values[4]"),
    (dict(values=np.ones(3)), "values has shape [3]"),
    (dict(values=np.ones((5, 2))), "values has 2 columns"),
    (dict(weight=np.array([1, 1, 1, -2, 1.0])), "weight[3] = -2"),
    (dict(weight=np.ones(6)), "weight has 6 elements"),
    (dict(theta_i=np.ones((5, 1))), "theta_i has shape [5, 1]"),
    (dict(theta_i=["a"] * 5), "theta_i: not an array of numbers"),
])
def test_from_arrays_validation_names_the_array_and_index(change, needle):
    kw = dict(GOOD, values=np.ones(N))
    kw.update(change)
    with pytest.raises(ValueError) as e:
        brdfkit.SampleSet.from_arrays(kw.pop("theta_i"), kw.pop("phi_i"), kw.pop("theta_v"),
                                      kw.pop("phi_v"), kw.pop("values"), **kw)
    assert isinstance(e.value, brdfkit.DataError)
    assert needle in str(e.value), str(e.value)


def test_from_arrays_layouts_round_trip():
    rgb = np.arange(15, dtype=float).reshape(5, 3) / 10
    s = brdfkit.SampleSet.from_arrays(*GOOD.values(), rgb, weight=np.arange(5.0))
    assert s.layout == "rgb" and len(s) == 5
    np.testing.assert_array_equal(s.to_arrays()["rgb"], rgb)
    spec = np.ones((5, 4))
    s = brdfkit.SampleSet.from_arrays(*GOOD.values(), spec, lambda_nm=[400, 500, 600, 700])
    assert s.layout == "spectral"
    np.testing.assert_array_equal(s.to_arrays()["lambda_nm"], [400, 500, 600, 700])
    s2 = pickle.loads(pickle.dumps(s))
    assert s2.sha256() == s.sha256()
    with pytest.raises(brdfkit.DataError):
        brdfkit.SampleSet.from_arrays(*GOOD.values(), spec, lambda_nm=[400, 500])


@pytest.mark.parametrize("change,needle", [
    (dict(theta_i=np.array([0.1, 4.0])), "theta_i[1] = 4 is outside [0, π]"),
    (dict(phi_v=np.array([0.1, np.nan])), "phi_v[1]"),
    (dict(theta_v=np.array([0.1, 0.2, 0.3])), "theta_v has 3 elements"),
])
def test_eval_validation(change, needle):
    m = brdfkit.Material("lambert", rho_d=0.5)
    kw = dict(theta_i=np.array([0.1, 0.2]), phi_i=np.zeros(2), theta_v=np.array([0.1, 0.2]), phi_v=np.zeros(2))
    kw.update(change)
    with pytest.raises(brdfkit.DataError) as e:
        m.eval(**kw)
    assert needle in str(e.value), str(e.value)
    with pytest.raises(brdfkit.DataError):
        m.eval(0.1, 0.0, 0.1, 0.0, lambda_nm=-5.0)


def test_report_pickles_and_round_trips_json(tables):
    r = brdfkit.fit(tables["ct_rgb"], "cook-torrance")
    for r2 in (pickle.loads(pickle.dumps(r)), brdfkit.FitReport.from_json(r.to_json())):
        assert r2.to_dict() == r.to_dict()


def test_the_gil_is_released_during_a_fit():
    m = brdfkit.Material("cook-torrance", rho_d=0.1, rho_s=0.6, m=0.2, f0=0.04)
    s = brdfkit.synth(m, samples=150_000, seed=2)
    ticks = 0
    t = threading.Thread(target=lambda: brdfkit.fit(s, "cook-torrance"))
    t0 = time.perf_counter()
    t.start()
    while t.is_alive():
        ticks += 1
    dt = time.perf_counter() - t0
    t.join()
    # With the GIL held for the fit this loop could not run while it lasts.
    assert dt > 0.05, "the fit was too quick to tell"
    assert ticks > 1000, f"only {ticks} iterations in {dt:.2f} s: the GIL was held"


def test_fit_many_wants_lists(tables):
    with pytest.raises(TypeError):
        brdfkit.fit_many(tables["phong"], ["phong"])
    with pytest.raises(TypeError):
        brdfkit.fit_many([tables["phong"]], "phong")


def test_measured_cornell_table_fits_as_the_cli(cli):
    from conftest import REPO

    f = REPO.parent / "shared" / "data" / "cornell" / "krylon_blue.astm"
    if not f.exists():
        pytest.skip(f"{f} is absent: the measured cross-check is skipped")
    for model in ("phong", "cook-torrance"):
        want = cli.json("fit", f, "--model", model, "--max-theta", "80", "--json")
        got = brdfkit.fit(str(f), model, max_theta_deg=80).to_dict()
        same_numbers(without_timing(got), without_timing(want))
