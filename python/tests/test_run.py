"""run(): a dict equals its TOML file; a run resumes from its checkpoints; Ctrl-C stops a
long run within seconds and the next run resumes."""

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pandas as pd

import tubewrap

STUDY = {
    "sweep": [
        {"name": "single", "scene": "single", "rho": [0.1], "u": [2.5, 3.0], "points": 300},
        {"name": "tube", "scene": "tube", "rho": [0.1], "u": [2.5, 3.0], "points": 300},
    ],
    "derived": [{"name": "dE", "formula": "tube - single"}],
}

TOML = """
[[sweep]]
name = "single"
scene = "single"
rho = [0.1]
u = [2.5, 3.0]
points = 300

[[sweep]]
name = "tube"
scene = "tube"
rho = [0.1]
u = [2.5, 3.0]
points = 300

[[derived]]
name = "dE"
formula = "tube - single"
"""

ENERGY = ["rho", "u", "E", "E_be", "E_ad", "wrapped_fraction", "status", "phase", "branch"]


def test_a_dict_runs_as_its_toml_file(tmp_path):
    a = tubewrap.run(STUDY, out=tmp_path / "a")
    path = tmp_path / "study.toml"
    path.write_text(TOML)
    b = tubewrap.run(path, out=tmp_path / "b")
    assert set(a.tables) == {"single", "tube"} and set(a.derived) == {"dE"}
    for name in a.tables:
        assert isinstance(a.tables[name], pd.DataFrame)
        pd.testing.assert_frame_equal(a.tables[name][ENERGY], b.tables[name][ENERGY])
    pd.testing.assert_frame_equal(a.derived["dE"], b.derived["dE"])
    # ΔE is the difference of the two sweeps' energies, row by row.
    dE = a.tables["tube"]["E"] - a.tables["single"]["E"]
    assert (abs(a.derived["dE"]["dE"] - dE) < 1e-12).all()


def test_a_rerun_reuses_the_checkpoints(tmp_path):
    tubewrap.run(STUDY, out=tmp_path)
    stamp = (tmp_path / "single" / "checkpoint.jsonl").read_text()
    again = tubewrap.run(STUDY, out=tmp_path)
    assert (tmp_path / "single" / "checkpoint.jsonl").read_text() == stamp, "nothing recomputed"
    assert len(again.tables["single"]) == 2


def test_ctrl_c_interrupts_a_long_run_and_it_resumes(tmp_path):
    # 40 states of about 0.1 s each: long enough to interrupt in the middle.
    config = {
        "sweep": [{"name": "long", "scene": "single", "rho": [0.05], "u": {"from": 1.0, "to": 4.9, "step": 0.1}, "points": 600}]
    }
    script = textwrap.dedent(
        f"""
        import signal, sys, tubewrap
        # (Python leaves SIGINT ignored when it starts so, as a background job of a shell
        # without job control does: the interrupt is what is tested, not the launcher.)
        signal.signal(signal.SIGINT, signal.default_int_handler)
        try:
            tubewrap.run({config!r}, out={str(tmp_path)!r})
        except KeyboardInterrupt as e:
            print("interrupted:", e)
            sys.exit(3)
        print("finished")
        """
    )
    proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    ckpt = tmp_path / "long" / "checkpoint.jsonl"
    deadline = time.time() + 60
    while time.time() < deadline and not (ckpt.exists() and ckpt.read_text().count("\n") >= 3):
        time.sleep(0.05)
    sent = time.time()
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=30)
    waited = time.time() - sent
    assert proc.returncode == 3, (out, err)
    assert waited < 2.0, f"{waited:.2f} s from Ctrl-C to the exception"
    done = ckpt.read_text().count("\n")
    assert 3 <= done < 40
    rerun = tubewrap.run(config, out=tmp_path)
    assert len(rerun.tables["long"]) == 40
    assert ckpt.read_text().count("\n") == 40, "the rerun added only the missing states"


def test_progress_counts_every_state_up_to_the_total(tmp_path):
    seen = []
    tubewrap.run(STUDY, out=tmp_path, progress=lambda done, total: seen.append((done, total)))
    assert seen, "reported at least once"
    assert all(total == 4 for _, total in seen), "4 states in the study"
    assert [d for d, _ in seen] == sorted(d for d, _ in seen), "counts only grow"
    assert seen[-1] == (4, 4)


def test_a_failing_progress_callback_stops_the_run_with_its_error(tmp_path):
    def broken(done, total):
        raise ZeroDivisionError("from the callback")

    try:
        tubewrap.run(STUDY, out=tmp_path, progress=broken)
    except ZeroDivisionError as e:
        assert "from the callback" in str(e)
    else:
        raise AssertionError("the callback's error reached the caller")


def test_progress_true_shows_a_bar_on_stderr(tmp_path, capsys, monkeypatch):
    # Without tqdm the bar is a line on stderr, ending at the total.
    monkeypatch.setitem(sys.modules, "tqdm.auto", None)
    tubewrap.run(STUDY, out=tmp_path, progress=True)
    assert capsys.readouterr().err.rstrip().endswith("tubewrap: 4/4 states")


def test_no_progress_writes_nothing(tmp_path, capsys):
    tubewrap.run(STUDY, out=tmp_path, progress=False)
    assert capsys.readouterr().err == ""
