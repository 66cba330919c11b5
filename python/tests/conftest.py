"""Shared fixtures: the brdfkit CLI (the reference every function is checked
against) and synthetic tables written by it."""

import json
import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def _binary() -> Path:
    env = os.environ.get("BRDFKIT_BIN")
    if env:
        return Path(env)
    b = REPO / "target" / "release" / "brdfkit"
    if not b.exists():
        subprocess.run(["cargo", "build", "--release", "--bin", "brdfkit"], cwd=REPO, check=True)
    return b


BIN = _binary()


class Cli:
    """Runs the brdfkit binary."""

    def run(self, *args, check=True):
        p = subprocess.run([str(BIN), *map(str, args)], capture_output=True, text=True)
        if check and p.returncode != 0:
            raise AssertionError(f"brdfkit {args} exited {p.returncode}: {p.stderr}")
        return p

    def json(self, *args):
        return json.loads(self.run(*args).stdout)

    def synth(self, path, model, params, samples=4000, seed=1, *extra):
        self.run("synth", "--model", model, "--params", params, "--samples", samples,
                 "--seed", seed, "-o", path, *extra)
        return str(path)


@pytest.fixture(scope="session")
def cli():
    return Cli()


@pytest.fixture(scope="session")
def tables(tmp_path_factory, cli):
    """Synthetic CSV tables: mono Phong, RGB Cook–Torrance, noisy Phong."""
    d = tmp_path_factory.mktemp("tables")
    return {
        "phong": cli.synth(d / "phong.csv", "phong", "rho_d=0.2,rho_s=0.5,f=40", 4000, 3),
        "ct_rgb": cli.synth(d / "ct.csv", "cook-torrance",
                            "rho_d=0.1:0.2:0.3,rho_s=0.6,m=0.25,f0=0.04", 4000, 5),
        "noisy": cli.synth(d / "noisy.csv", "phong", "rho_d=0.3,rho_s=0.3,f=15", 3000, 7,
                           "--noise", "0.05"),
    }


def same_numbers(a, b, tol=1e-12, path="$"):
    """Recursive equality of JSON values, numbers to `tol` (relative or absolute)."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and a.keys() == b.keys(), f"{path}: keys {a.keys()} vs {b.keys()}"
        for k in a:
            same_numbers(a[k], b[k], tol, f"{path}.{k}")
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), f"{path}: lengths differ"
        for i, (x, y) in enumerate(zip(a, b)):
            same_numbers(x, y, tol, f"{path}[{i}]")
    elif isinstance(a, float) or isinstance(b, float):
        assert abs(a - b) <= tol * max(1.0, abs(a), abs(b)), f"{path}: {a} vs {b}"
    else:
        assert a == b, f"{path}: {a!r} vs {b!r}"


def without_timing(d):
    """A report dict less its wall-clock fields (seconds, the trace's times)."""
    d = dict(d)
    d.pop("seconds", None)
    d["trace"] = [e for _, e in d.get("trace", [])]
    return d
