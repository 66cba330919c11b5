"""brdfkit.dask.fit_many on LocalCluster(n_workers=2, threads_per_worker=1,
processes=True): equal to the sequential results exactly, a resumable
journal in `brdfkit batch`'s format, and no finished fit lost when workers
are killed or restarted mid-run."""

import json
import os
import signal
import threading
import time

import pytest

import brdfkit

distributed = pytest.importorskip("distributed")
import brdfkit.dask  # noqa: E402

from conftest import without_timing  # noqa: E402

MODELS = ["lambert", "phong", "cook-torrance"]


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       dashboard_address=None, silence_logs=40)
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


@pytest.fixture(scope="module")
def inputs(tmp_path_factory, cli):
    d = tmp_path_factory.mktemp("dask")
    paths = [cli.synth(d / f"t{k:02d}.csv", "cook-torrance",
                       f"rho_d=0.1,rho_s=0.5,m={0.1 + 0.05 * k},f0=0.04", 20000, k)
             for k in range(8)]
    mem = brdfkit.synth(brdfkit.Material("phong", rho_d=0.2, rho_s=0.5, f=30), samples=5000, seed=3)
    return paths + [mem]


def strip(r):
    return without_timing(r.to_dict())


def journal_lines(path):
    with open(path) as f:
        return [json.loads(l) for l in f if l.strip()]


def test_equal_to_sequential_exactly_and_in_input_order(client, inputs, tmp_path):
    seq = brdfkit.fit_many(inputs, MODELS)
    par = brdfkit.dask.fit_many(inputs, MODELS, client, output=tmp_path / "r.jsonl")
    assert [strip(r) for r in par] == [strip(r) for r in seq]
    lines = journal_lines(tmp_path / "r.jsonl")
    assert len(lines) == len(inputs) * len(MODELS)
    for l in lines:
        for k in ("input", "bytes", "sha256", "settings", "model", "params", "error"):
            assert k in l
    # A rerun has nothing to fit: the same reports, read back, no new lines.
    again = brdfkit.dask.fit_many(inputs, MODELS, client, output=tmp_path / "r.jsonl")
    assert [strip(r) for r in again] == [strip(r) for r in seq]
    assert len(journal_lines(tmp_path / "r.jsonl")) == len(lines)


def test_cli_batch_and_dask_resume_each_others_journals(cli, client, inputs, tmp_path):
    out = tmp_path / "r.jsonl"
    files = [p for p in inputs if isinstance(p, str)]
    cli.run("batch", *files[:3], "--models", "phong", "-o", out, "--quiet")
    res = brdfkit.dask.fit_many(files[:5], ["phong"], client, output=out)
    assert len(journal_lines(out)) == 5
    p = cli.run("batch", *files[:5], "--models", "phong", "-o", out)
    assert "0 fitted, 5 already recorded" in p.stderr
    seq = brdfkit.fit_many(files[:5], ["phong"])
    assert [strip(r) for r in res] == [strip(r) for r in seq]


def test_bad_input_is_a_recorded_failure(client, inputs, tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("theta_i,phi_i,theta_v,phi_v,value\n0.1,0,0.2,3,-1\n")
    out = tmp_path / "r.jsonl"
    res = brdfkit.dask.fit_many([inputs[0], str(bad)], ["phong"], client, output=out, errors="return")
    assert isinstance(res[0], brdfkit.FitReport)
    assert isinstance(res[1], brdfkit.ParseError)
    assert str(res[1]) == str(brdfkit.fit_many([str(bad)], ["phong"], errors="return")[0])
    lines = journal_lines(out)
    assert isinstance(lines[-1]["error"], str) or isinstance(lines[0]["error"], str)
    with pytest.raises(brdfkit.ParseError):
        brdfkit.dask.fit_many([str(bad)], ["phong"], client)


def run_interrupted(client, inputs, out, interrupt):
    """Starts the batch in a thread, calls `interrupt` once 3 fits are
    recorded, and returns the exception the batch ended with (or None)."""
    box = {}

    def go():
        try:
            box["res"] = brdfkit.dask.fit_many(inputs, MODELS, client, output=out)
        except BaseException as e:  # noqa: BLE001 - the test inspects it
            box["exc"] = e

    t = threading.Thread(target=go)
    t.start()
    t0 = time.time()
    while (not out.exists() or len(journal_lines(out)) < 3) and time.time() - t0 < 120 and t.is_alive():
        time.sleep(0.01)
    done_before = len(journal_lines(out)) if out.exists() else 0
    interrupt()
    t.join(180)
    assert not t.is_alive(), "the batch hung after the interruption"
    return box, done_before


def check_complete(client, inputs, out, seq):
    before = journal_lines(out)
    keys = [(l["sha256"], l["model"], l["settings"]) for l in before]
    assert len(keys) == len(set(keys)), "a fit recorded twice"
    res = brdfkit.dask.fit_many(inputs, MODELS, client, output=out)
    after = journal_lines(out)
    assert after[: len(before)] == before, "finished lines were lost or rewritten"
    keys = [(l["sha256"], l["model"], l["settings"]) for l in after]
    assert len(keys) == len(set(keys)) == len(inputs) * len(MODELS)
    assert [strip(r) for r in res] == [strip(r) for r in seq]
    return len(before)


def test_client_restart_mid_run_loses_no_finished_fit(client, inputs, tmp_path):
    seq = brdfkit.fit_many(inputs, MODELS)
    out = tmp_path / "r.jsonl"
    box, done_before = run_interrupted(client, inputs, out, lambda: client.restart())
    kept = check_complete(client, inputs, out, seq)
    assert kept >= done_before >= 3
    print(f"restart: {kept} fits kept, the rerun added {len(inputs) * len(MODELS) - kept}; "
          f"the interrupted run ended with {type(box.get('exc')).__name__ if 'exc' in box else 'no error'}")


def test_a_killed_worker_process_loses_no_finished_fit(client, inputs, tmp_path):
    seq = brdfkit.fit_many(inputs, MODELS)
    out = tmp_path / "r.jsonl"

    def kill_one():
        pids = client.run(os.getpid)
        os.kill(next(iter(pids.values())), signal.SIGKILL)

    box, done_before = run_interrupted(client, inputs, out, kill_one)
    if "res" in box:
        # Dask re-ran the lost task on a live worker: the run itself completed.
        assert [strip(r) for r in box["res"]] == [strip(r) for r in seq]
    kept = check_complete(client, inputs, out, seq)
    assert kept >= done_before >= 3
