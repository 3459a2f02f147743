"""The Python module against the command line: the same tables byte for byte, the same
keywords as the flags, the same refusals; the interpreter's lock released; Ctrl-C stops a run
that then resumes to the bytes of one never stopped.

Run with the module installed (`pip install .`) and the binary built (`cargo build`; the
binary is OVERTURN_BIN, else target/debug/overturn): `pytest tests/python`.
"""

import _thread
import csv
import importlib.util
import inspect
import os
import re
import subprocess
import sys
import threading

import numpy as np
import pytest

import overturn

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
BIN = os.environ.get("OVERTURN_BIN", os.path.join(ROOT, "target", "debug", "overturn"))
BODY = os.path.join(ROOT, "bodies", "rotor_case1.toml")

# A capture small enough for a test (about 0.3 s on the batched engine at 2 threads) and
# large enough to span several of the engine's chunks of 4096 samples.
CAPTURE = dict(samples=12288, engine="batch", seed=3, threads=2)


def cli(*args, cwd=ROOT):
    """Runs the binary; its stdout."""
    r = subprocess.run([BIN, *args], cwd=cwd, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return r.stdout


def csv_files(folder):
    return sorted(f for f in os.listdir(folder) if f.endswith(".csv"))


def read(path):
    with open(path, "rb") as f:
        return f.read()


def test_predict_writes_the_command_lines_bytes_and_returns_its_numbers(tmp_path):
    a, b = tmp_path / "cli", tmp_path / "py"
    cli("predict", BODY, "--out", str(a))
    p = overturn.predict(overturn.load(BODY), out=b)
    assert csv_files(a) == csv_files(b) == [
        "rotor_case1_predict.csv", "rotor_case1_predict_itinerary.csv", "rotor_case1_slow.csv"]
    for f in csv_files(a):
        assert read(a / f) == read(b / f), f
    assert sorted(p.tables) == ["predict", "predict_itinerary", "slow"]
    assert sorted(p.files) == sorted(str(b / f) for f in os.listdir(b))
    # The attributes are the table's numbers, as the CSV holds them (shortest round trip).
    with open(a / "rotor_case1_predict.csv") as f:
        row = next(csv.DictReader(f))
    assert p.tau_star == float(row["tau_star"])
    assert p.theta_star == float(row["theta_star"])
    assert p.rho_star == float(row["rho_star"])
    assert p.p_into_d2 == float(row["p_into_d2"])
    assert p.p_into_d3 == float(row["p_into_d3"])
    assert p.case == row["case"] and p.k == int(row["k"])
    # And the text is what the command line prints, but for its last line (the files).
    printed = cli("predict", BODY, "--out", str(a))
    assert p.text.splitlines()[:-1] == printed.splitlines()[:-1]


def test_a_run_without_out_writes_nothing_and_returns_the_same_columns(tmp_path):
    a = tmp_path / "cli"
    cli("capture", BODY, "--out", str(a), *flags(CAPTURE))
    before = set(os.listdir(tmp_path))
    c = overturn.capture(BODY, **CAPTURE)
    assert set(os.listdir(tmp_path)) == before and c.files == []
    assert sorted(c.tables) == ["capture", "capture_samples"]
    for name, table in c.tables.items():
        with open(a / f"rotor_case1_{name}.csv") as f:
            rows = list(csv.DictReader(f))
        assert len(table) == len(rows) and table.columns == list(rows[0])
        for col in table.columns:
            got = table[col]
            if got.dtype.kind == "f":
                want = np.array([float(r[col]) if r[col] else np.nan for r in rows])
                assert np.array_equal(got, want, equal_nan=True), col
            elif got.dtype.kind == "i":
                assert got.dtype == np.int64
                assert np.array_equal(got, [int(r[col]) for r in rows]), col
            elif got.dtype.kind == "b":
                assert list(got) == [r[col] == "true" for r in rows], col
            else:
                assert list(got) == [r[col] for r in rows], col
    assert c["capture"].provenance["command_line"].startswith("overturn capture ")
    assert c["capture_samples"].provenance["rows"] == CAPTURE["samples"]


def flags(kw):
    return [w for k, v in kw.items() for w in (f"--{k.replace('_', '-')}", str(v))]


def test_capture_writes_the_command_lines_bytes(tmp_path):
    a, b = tmp_path / "cli", tmp_path / "py"
    cli("capture", BODY, "--out", str(a), *flags(CAPTURE))
    overturn.capture(BODY, out=b, **CAPTURE)
    assert csv_files(a) == csv_files(b) and csv_files(a)
    for f in csv_files(a):
        assert read(a / f) == read(b / f), f


def help_flags(words):
    """The flags the command line's help lists for the command `words`."""
    text = cli(*words, "--help")
    found = set(re.findall(r"^\s+(?:-\w, )?--([a-z0-9-]+)", text, re.M))
    return {f.replace("-", "_") for f in found} - {"help", "version", "quiet"}


@pytest.mark.parametrize("name", overturn.commands())
def test_every_flag_of_every_command_is_a_keyword_of_its_function(name):
    spec = next(s for s in overturn._SPECS if s["name"] == name)
    params = inspect.signature(getattr(overturn, name)).parameters
    keywords = {k for k, p in params.items() if p.kind == p.KEYWORD_ONLY} - {"progress"}
    assert keywords == help_flags(spec["words"])


def test_the_stubs_are_those_the_commands_give():
    spec = importlib.util.spec_from_file_location(
        "stubgen", os.path.join(ROOT, "python", "stubgen.py"))
    stubgen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(stubgen)
    with open(os.path.join(ROOT, "python", "overturn", "__init__.pyi"), encoding="utf-8") as f:
        committed = f.read()
    assert committed == stubgen.stubs(overturn._SPECS), "run python python/stubgen.py"


@pytest.mark.parametrize("kw, cls, kind, words", [
    (dict(samples=0), overturn.SettingsError, "ensemble.setting", ["samples 0", "[1,"]),
    (dict(eps="abc"), overturn.SettingsError, "cli.valuevalidation", ["'abc'", "'eps'"]),
    (dict(engine="bogus"), overturn.SettingsError, "cli.invalidvalue", ["'bogus'", "engine"]),
    (dict(rtol=1e-9, integrator="fixed"), overturn.SettingsError, "run.not_applicable",
     ["rtol", "fixed"]),
    (dict(values=[1e-3]), overturn.SettingsError, "run.needs", ["values needs sweep"]),
    (dict(epz=1), overturn.SettingsError, "python.keyword", ["'epz'", "eps"]),
    (dict(no_samples=3), overturn.SettingsError, "python.keyword", ["no_samples", "True"]),
])
def test_a_refused_keyword_raises_the_command_lines_message_in_keywords(kw, cls, kind, words):
    with pytest.raises(cls) as e:
        overturn.capture(BODY, **kw)
    assert isinstance(e.value, overturn.Error)
    assert e.value.kind == kind
    text = str(e.value)
    assert "--" not in text, text
    for w in words:
        assert w in text, text


def test_a_bad_body_file_raises_a_body_error_naming_it(tmp_path):
    with pytest.raises(overturn.BodyError) as e:
        overturn.load(tmp_path / "none.toml")
    assert "none.toml" in str(e.value) and e.value.kind == "body.read"
    bad = tmp_path / "bad.toml"
    bad.write_text(open(BODY).read().replace("epsilon = 1e-3", "epsilon = 7"))
    with pytest.raises(overturn.Error) as e:
        overturn.predict(bad)
    assert "bad.toml" in str(e.value) and "epsilon" in str(e.value)


def test_a_body_written_in_a_cell_is_the_body_of_its_file():
    text = open(BODY).read()
    b = overturn.Body.from_toml(text, name="rotor_case1")
    a = overturn.load(BODY)
    assert (b.name, b.eps, b.g_norm, b.horizon, b.initial) == (
        a.name, a.eps, a.g_norm, a.horizon, a.initial)
    assert overturn.predict(b).tau_star == overturn.predict(a).tau_star
    folder = os.path.dirname(b.path)
    del b
    import gc
    gc.collect()
    assert not os.path.exists(folder)


def test_a_body_in_a_cell_finds_its_model_from_base_dir():
    path = os.path.join(ROOT, "bodies", "satellite_urdf.toml")
    if not os.path.exists(path):
        pytest.skip("no shipped URDF body")
    b = overturn.Body.from_toml(open(path).read(), base_dir=os.path.dirname(path),
                                name="satellite_urdf")
    assert overturn.predict(b).tau_star == overturn.predict(path).tau_star


def test_the_progress_callable_sees_every_sample():
    seen = []
    overturn.capture(BODY, progress=lambda d, t: seen.append((d, t)), **CAPTURE)
    assert seen and seen[-1] == (CAPTURE["samples"], CAPTURE["samples"])
    assert all(a[0] <= b[0] for a, b in zip(seen, seen[1:]))


def test_a_run_releases_the_interpreters_lock():
    ticks, stop = [], threading.Event()

    def tick():
        while not stop.is_set():
            ticks.append(1)
            stop.wait(0.005)

    t = threading.Thread(target=tick)
    t.start()
    n0 = len(ticks)
    overturn.capture(BODY, **CAPTURE)
    during = len(ticks) - n0
    stop.set()
    t.join()
    # The call takes ~0.3 s; with the lock held the other thread could not tick at all.
    assert during >= 3, during


def test_ctrl_c_stops_a_capture_which_resumes_to_the_bytes_of_one_never_stopped(tmp_path):
    whole, cut = tmp_path / "whole", tmp_path / "cut"
    overturn.capture(BODY, out=whole, **CAPTURE)
    fired = []

    def interrupt(done, total):
        # Ctrl-C once the first chunk is done: the run is then mid-way.
        if done >= 4096 and not fired:
            fired.append(done)
            _thread.interrupt_main()

    with pytest.raises(KeyboardInterrupt):
        overturn.capture(BODY, out=cut, progress=interrupt, **CAPTURE)
    assert fired
    left = sorted(os.listdir(cut))
    assert "rotor_case1_capture_samples.csv.partial" in left, left
    assert not any(f.endswith(".lock") for f in left), left
    overturn.capture(BODY, out=cut, resume=True, **CAPTURE)
    assert csv_files(whole) == csv_files(cut)
    for f in csv_files(whole):
        assert read(whole / f) == read(cut / f), f


def test_what_a_run_makes_beside_its_tables_comes_back_as_its_bytes(tmp_path):
    arm = os.path.join(ROOT, "bodies", "arm.toml")
    cli("export", "mjcf", arm, "--out", str(tmp_path))
    r = overturn.export_mjcf(arm)
    made = [f for f in os.listdir(tmp_path) if not f.endswith((".csv", ".provenance.toml"))]
    assert any(f.endswith(".xml") for f in made) and sorted(r.documents) == sorted(made)
    for f in made:
        # The body file written back names the command line that wrote it: its own words
        # (a private folder, `--out=`), the one line that differs.
        same = [l for l in r.documents[f].splitlines() if not l.startswith(b"#   overturn ")]
        want = [l for l in read(tmp_path / f).splitlines() if not l.startswith(b"#   overturn ")]
        assert same == want, f
    assert len(r["trajectory"]) > 0


def test_a_capture_returns_the_lines_the_command_line_prints(tmp_path):
    printed = cli("capture", BODY, "--out", str(tmp_path), *flags(CAPTURE))
    c = overturn.capture(BODY, **CAPTURE)
    # The point's line but for its seconds at the end.
    strip = lambda t: [l.rsplit(";", 1)[0] for l in t.splitlines() if l.startswith("ε =")]
    assert strip(c.text) and strip(c.text) == strip(printed)


def test_a_progress_callable_is_told_only_once_the_total_is_known():
    seen = []
    overturn.reduced(BODY, progress=lambda d, t: seen.append((d, t)))
    overturn.overturn_times(BODY, samples=64, threads=2, progress=lambda d, t: seen.append((d, t)))
    assert seen and all(t > 0 for _, t in seen)


def test_a_body_in_a_cell_is_refused_at_the_line_of_its_text(tmp_path):
    text = open(BODY).read().replace("epsilon = 1e-3", "epsilonn = 1e-3")
    f = tmp_path / "typo.toml"
    f.write_text(text)
    with pytest.raises(overturn.BodyError) as from_file:
        overturn.load(f)
    with pytest.raises(overturn.BodyError) as from_text:
        overturn.Body.from_toml(text, name="typo")
    assert str(from_text.value).replace("<Body.from_toml text typo.toml>", str(f)) == str(
        from_file.value)


def test_wrong_types_and_words_that_are_not_flags():
    with pytest.raises(overturn.SettingsError, match="body takes a Body or a path"):
        overturn.predict(None)
    with pytest.raises(overturn.SettingsError, match="out takes a folder"):
        overturn.predict(BODY, out=False)
    mujoco = os.environ.get("OVERTURN_FEATURES", "")
    if "mujoco" not in mujoco:
        with pytest.raises(overturn.SettingsError) as e:
            overturn.capture(BODY, engine="mujoco", samples=16)
        # cargo's flag is not a keyword: it stays as the command line gives it.
        assert "--features mujoco" in str(e.value) and e.value.kind == "run.not_built"


def test_tables_are_typed_columns():
    p = overturn.predict(BODY)
    t = p["predict"]
    assert t["tau_star"].dtype == np.float64 and t["k"].dtype == np.int64
    assert t["case"].dtype.kind == "U" and len(t) == 1
    assert list(t) == t.columns
    if importlib.util.find_spec("pandas"):
        assert list(t.to_pandas().columns) == t.columns


if __name__ == "__main__":
    sys.exit(pytest.main([__file__, "-v"]))
