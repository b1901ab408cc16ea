"""The compiler API against the command line: round trips, exports, errors, check, equiv."""

from __future__ import annotations

import csv
import json
import pickle
from pathlib import Path

import numpy as np
import pytest

import tlc
from conftest import FIXTURES, ROOT, cli_json, run_cli

SPECS = [
    ("fixtures/specs/grid.tl", False, []),
    ("fixtures/specs/grid.tl", True, []),
    ("fixtures/specs/grid_flat.tl", False, []),
    ("fixtures/specs/particle.tl", False, []),
    ("fixtures/specs/particle.tl", True, ["th=0.2"]),
]


@pytest.mark.parametrize("path,flat,sets", SPECS)
def test_compile_save_load_is_the_bytes_of_tlc_compile(tmp_path, in_root, path, flat, sets):
    out = tmp_path / "cli.json"
    args = ["compile", path, "-o", str(out)] + (["--flat"] if flat else [])
    for s in sets:
        args += ["--set", s]
    run_cli(args)
    art = tlc.compile(path, flat=flat, set=sets)
    saved = tmp_path / "py.json"
    art.save(saved)
    assert saved.read_bytes() == out.read_bytes()
    assert art.to_json().encode() == out.read_bytes()
    loaded = tlc.Artifact.load(saved)
    assert loaded == art
    assert loaded.to_json() == art.to_json()
    # a Path, and a dict of overrides, work the same
    overrides = {k: float(v) for k, v in (s.split("=") for s in sets)}
    again = tlc.compile(Path(path), flat=flat, set=overrides)
    assert again.to_json() == art.to_json()
    assert pickle.loads(pickle.dumps(art)) == art


def test_save_is_atomic_and_leaves_no_temporary(tmp_path):
    art = tlc.compile(tlc.GRID_SPEC, name="grid.tl")
    target = tmp_path / "fsa.json"
    target.write_text("old")
    art.save(target)
    assert target.read_text() == art.to_json()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fsa.json"]
    with pytest.raises(OSError):
        art.save(tmp_path / "missing" / "fsa.json")
    assert target.read_text() == art.to_json()


def test_spec_text_compiles_like_its_file(in_root):
    text = (FIXTURES / "specs/grid.tl").read_text()
    a = tlc.compile(text, name="fixtures/specs/grid.tl")
    b = tlc.compile("fixtures/specs/grid.tl")
    assert a == b
    assert a.tasks == ["phi1", "phi2", "main"]
    assert a.root == "main"
    assert a.vars == ["x", "y"]
    assert [n for n, _ in a.predicates] == ["A", "B", "C", "D"]
    assert a.predicates[0][1] == "abs(x - 1) + abs(y - 1) < 1.5"
    assert a.is_hierarchical() and not a.is_hierarchical("phi1")
    assert tlc.compile(text, task="phi2").root == "phi2"


@pytest.mark.parametrize("flat", [False, True])
def test_exports_equal_the_cli(tmp_path, in_root, flat):
    path = "fixtures/specs/particle.tl"
    art = tlc.compile(path, flat=flat)
    fsa = tmp_path / "fsa.json"
    art.save(fsa)
    assert art.to_hoa() == run_cli(["hoa", str(fsa)]).stdout
    assert art.to_dot() == run_cli(["dot", str(fsa)]).stdout
    assert art.to_dot("R2") == run_cli(["dot", str(fsa), "--task", "R2"]).stdout
    assert art.to_hoa("R1") == run_cli(["hoa", str(fsa), "--task", "R1"]).stdout
    assert art.to_lomap() == run_cli(["lomap", str(fsa)]).stdout
    assert art.to_lomap("R3") == run_cli(["lomap", str(fsa), "--task", "R3"]).stdout
    assert art.to_reward_machine("R1") == run_cli(["rm", str(fsa), "--task", "R1"]).stdout
    assert art.stats() == cli_json(["stats", str(fsa), "--json"])["tasks"]


def test_particle_stats_are_the_readmes(in_root):
    stats = {s["name"]: s for s in tlc.compile("fixtures/specs/particle.tl", flat=True).stats()}
    assert (stats["main"]["states"], stats["main"]["edges"], stats["main"]["edges_total"]) == (8, 26, 27)
    flat = stats["main.flat"]
    assert (flat["states"], flat["edges"], flat["edges_total"]) == (48, 485, 486)


def _error_fixtures():
    return sorted(p for p in (FIXTURES / "errors").iterdir() if p.suffix in (".tl", ".ltl"))


@pytest.mark.parametrize("path", _error_fixtures(), ids=lambda p: p.name)
def test_errors_carry_the_rendered_diagnostic_and_location(path):
    text = path.read_text().rstrip("\n")
    golden = (path.with_suffix(".err")).read_text().rstrip("\n")
    with pytest.raises(tlc.SpecError) as caught:
        if path.suffix == ".tl":
            tlc.compile(text, name=path.name)
        else:
            tlc.compile_formula(text, name=path.name)
    e = caught.value
    assert isinstance(e, ValueError) and isinstance(e, tlc.TlcError)
    assert str(e) == golden
    # the location line of the diagnostic: ` --> name:line:col`
    loc = [l for l in golden.splitlines() if l.strip().startswith("--> ")]
    if loc:
        _, line, col = loc[0].strip()[4:].rsplit(":", 2)
        assert (e.line, e.column) == (int(line), int(col))
        assert e.location == f"{path.name}:{line}:{col}"
    else:
        assert e.line is None and e.column is None


@pytest.mark.parametrize(
    "path", sorted((FIXTURES / "artifacts/invalid").glob("*.json")), ids=lambda p: p.name
)
def test_invalid_artifacts_raise_artifact_error_with_the_json_path(path):
    golden = path.with_suffix(".err").read_text().rstrip("\n")
    with pytest.raises(tlc.ArtifactError) as caught:
        tlc.Artifact.from_json(path.read_text(), name=path.name)
    assert str(caught.value) == golden


def test_other_errors_are_value_errors_with_kinds():
    with pytest.raises(tlc.UsageError):
        tlc.compile(tlc.GRID_SPEC, task="nope")
    with pytest.raises(tlc.HoaError):
        tlc.import_hoa("HOA: v1\nStates: x\n")
    with pytest.raises(tlc.ArtifactError) as caught:
        tlc.Artifact.from_json("{ not json")
    assert caught.value.line == 1 and caught.value.kind == "BadArtifact"
    for cls in (tlc.UsageError, tlc.HoaError, tlc.ArtifactError, tlc.SpecError, tlc.TraceError):
        assert issubclass(cls, ValueError)


def _read_csv(path: Path):
    with open(path) as f:
        rows = list(csv.reader(f))
    header, data = rows[0], np.array(rows[1:], dtype=np.float64)
    return header, data


TRACES = sorted((FIXTURES / "traces").glob("*.csv"))


@pytest.mark.parametrize("trace", TRACES, ids=lambda p: p.name)
@pytest.mark.parametrize("flat", [False, True])
def test_check_equals_cli_check_json(tmp_path, in_root, trace, flat):
    spec = "fixtures/specs/grid.tl"
    header, data = _read_csv(trace)
    rel = str(trace.relative_to(ROOT))
    cli = cli_json(["check", spec, rel, "--json"], ok_codes=(0, 1))
    got = tlc.check(spec, {h: data[:, i] for i, h in enumerate(header)})
    assert got._asdict() == cli
    # an artifact and an array in the artifact's var order give the same
    art = tlc.compile(spec, flat=flat)
    fsa = tmp_path / "fsa.json"
    art.save(fsa)
    cli = cli_json(["check", str(fsa), rel, "--json"], ok_codes=(0, 1))
    cols = [header.index(v) for v in art.vars]
    assert tlc.check(art, data[:, cols])._asdict() == cli
    for task in art.tasks:
        cli = cli_json(["check", str(fsa), rel, "--json", "--task", task], ok_codes=(0, 1))
        assert tlc.check(art, data[:, cols], task=task)._asdict() == cli


def test_check_on_random_particle_traces_equals_cli(tmp_path, in_root):
    rng = np.random.default_rng(3)
    art = tlc.compile("fixtures/specs/particle.tl")
    for k in range(4):
        data = rng.uniform(-1, 1, size=(30, len(art.vars)))
        # visit some sub-regions
        data[::3, 0:2] = data[::3, 4:6]
        path = tmp_path / f"t{k}.csv"
        with open(path, "w") as f:
            f.write(",".join(art.vars) + "\n")
            for row in data:
                f.write(",".join(repr(float(v)) for v in row) + "\n")
        cli = cli_json(["check", "fixtures/specs/particle.tl", str(path), "--json"], ok_codes=(0, 1))
        assert tlc.check(art, data)._asdict() == cli


def test_check_errors():
    art = tlc.compile(tlc.GRID_SPEC)
    with pytest.raises(tlc.TraceError):
        tlc.check(art, {"x": [1.0]})  # no column y
    with pytest.raises(tlc.UsageError):
        tlc.check(art, np.zeros((3, 5)))


def test_messages_speak_python(tmp_path, monkeypatch):
    """Issue 26, rows 10 and 12: a missing path was parsed as spec text ("found fixtures"),
    TooLargeError said `--max-states N`, NaN in a trace was a SpecError and inf was taken."""
    monkeypatch.chdir(tmp_path)
    with pytest.raises(FileNotFoundError, match=r"no spec file `fixtures/specs/grid.tl` \(from "):
        tlc.compile("fixtures/specs/grid.tl")
    assert tlc.compile("var x; task main = F (x > 1);").tasks == ["main"]  # one line with `;`: text
    with pytest.raises(tlc.TooLargeError) as caught:
        tlc.compile_formula(" & ".join(f"F p{i}" for i in range(8)), max_states=10)
    assert "max_states=N" in str(caught.value) and "--max-states" not in str(caught.value)
    assert "max_states=N" in caught.value.help
    with pytest.raises(tlc.UsageError) as caught:
        tlc.compile("var x; task a = F (x > 1); task b = F (x > 2);")
    assert 'task="NAME"' in str(caught.value) and "--task" not in str(caught.value)
    art = tlc.compile(tlc.GRID_SPEC)
    with pytest.raises(tlc.TraceError, match=r"`x` is NaN at step 1"):
        tlc.check(art, {"x": [1.0, np.nan], "y": [1.0, 1.0]})
    with pytest.raises(tlc.TraceError, match=r"`y` is inf at step 0"):
        tlc.check(art, {"x": [1.0, 1.0], "y": [np.inf, 1.0]})
    with pytest.raises(tlc.TraceError, match=r"`x` is -inf at step 0"):
        tlc.check(tlc.GRID_SPEC, np.array([[-np.inf, 1.0]]))


def test_deep_artifacts_load_and_hostile_hoa_is_refused(tmp_path):
    """Issue 26, rows 1 and 6: 26 nested `abs` wrote an artifact that `Artifact.load` could not
    read (serde_json's recursion limit); `States: 2000000000` killed the interpreter."""
    e = "x"
    for _ in range(40):
        e = f"abs({e} - 1)"
    art = tlc.compile(f"var x; pred A = {e} < 3; task main = F A;")
    art.save(tmp_path / "deep.json")
    assert tlc.Artifact.load(tmp_path / "deep.json") == art
    for states in ["2000000000", "30000000"]:
        hostile = f"HOA: v1\nStates: {states}\nStart: 0\nAP: 0\nAcceptance: 0 t\n--BODY--\nState: 0\n[t] 1\nState: 1\n[t] 1\n--END--\n"
        with pytest.raises((tlc.HoaError, tlc.TooLargeError), match="States"):
            tlc.import_hoa(hostile)


def test_powers_and_functions_against_numpy():
    """Issue 27, row 10: `^`, `**`, sin, cos, exp, log in predicates, their robustness (the
    difference of the two sides) against numpy's on random observations."""
    spec = """
    var x, y;
    const k = 3;
    pred A = (x - 2)^2 + (y - 3)**2 < 1;
    pred B = sin(x) * cos(y) + exp(-x) - log(y + 5) > 0.2;
    pred C = -x^k + 2 ^ 2 ^ 2 >= x ** -2;
    task main = F A;
    """
    art = tlc.compile(spec)
    sides = {
        "A": lambda x, y: 1 - ((x - 2) ** 2 + (y - 3) ** 2),
        "B": lambda x, y: np.sin(x) * np.cos(y) + np.exp(-x) - np.log(y + 5) - 0.2,
        "C": lambda x, y: (-(x**3) + 16) - x ** -2.0,
    }
    rng = np.random.default_rng(7)
    points = rng.uniform(-4, 4, size=(300, 2))
    for name, side in sides.items():
        for x, y in points:
            got = tlc.check(spec.replace("F A;", f"F {name};"), np.array([[x, y]])).robustness
            want = float(np.clip(side(x, y), -100.0, 100.0))
            assert got == pytest.approx(want, rel=1e-12, abs=1e-12), (name, x, y, got, want)
    assert [p for _, p in art.predicates][:1] == ["(x - 2) ^ 2 + (y - 3) ^ 2 < 1"]


def test_hoa_import_and_equiv(in_root):
    art = tlc.compile("fixtures/specs/particle.tl", flat=True)
    for task in ["R1", "R2", "R3"]:
        hoa = art.to_hoa(task)
        imported = tlc.import_hoa(hoa)
        r = tlc.equiv((art, task), imported)
        assert r.equivalent and r.counterexample is None and bool(r)
        assert tlc.equiv((art, task), hoa).equivalent
    lomap = tlc.import_lomap(art.to_lomap("R2"))
    assert tlc.equiv((art, "R2"), lomap).equivalent
    # the flat composition is the hierarchy's language (over predicates)
    r = tlc.equiv((art, "R1"), (art, "R3"))
    assert not r.equivalent and r.accepted_by in ("a", "b")
    # the counterexample is accepted by exactly the side named
    steps = r.counterexample
    data = {k: [1.0 if s[k] else 0.0 for s in steps] for k in steps[0]}
    one = tlc.compile_formula("F r11 | (F r12 & F r13)")
    other = tlc.compile_formula("F r31 & F r32")
    a_ok = tlc.check(one, {k: data.get(k, [0.0] * len(steps)) for k in one.vars}).satisfied
    b_ok = tlc.check(other, {k: data.get(k, [0.0] * len(steps)) for k in other.vars}).satisfied
    assert a_ok != b_ok and (a_ok if r.accepted_by == "a" else b_ok)


def test_equiv_counterexample_is_shortest_as_the_cli(tmp_path):
    a = tlc.compile_formula("F (a & F b)")
    b = tlc.compile_formula("F a & F b")
    r = tlc.equiv(a, b)
    assert not r.equivalent
    pa, pb = tmp_path / "a.json", tmp_path / "b.json"
    a.save(pa)
    b.save(pb)
    out = run_cli(["equiv", str(pa), str(pb)], ok_codes=(1,)).stdout
    assert len([l for l in out.splitlines() if l.startswith("step ")]) == len(r.counterexample)
    assert r.accepted_by == "b"


def test_compile_doc_explains_every_argument():
    """Issue 27 row 11: help(tlc.compile) says what each keyword does."""
    doc = tlc.compile.__doc__ or ""
    for arg in ["spec", "flat", "task", "set", "max_states", "name"]:
        assert f"`{arg}`" in doc, arg
    assert "--flat" in doc and "NAME=VALUE" in doc and "TooLargeError" in doc
