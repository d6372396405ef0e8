"""solve(): the same numbers as the CLI, arrays of the documented shapes, refusals as
InputError naming the keyword, failed states without energies."""

import json
import math
import subprocess
import threading
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import tubewrap

# Energies are the library's own doubles passed through JSON: equal to the CLI's to the
# last bits (1e-12 leaves room only for printing).
SAME = 1e-12


def cli_json(cli, *args):
    out = subprocess.run([str(cli), "solve", *args, "--json"], capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


@pytest.mark.parametrize(
    "kwargs, flags",
    [
        (dict(scene="single", rho=0.1, u=3.0, points=300), ["--scene", "single", "--rho", "0.1", "--u", "3", "--points", "300"]),
        (dict(scene="tube", rho=0.05, u=2.5, points=400, sigma=0.2), ["--scene", "tube", "--rho", "0.05", "--u", "2.5", "--points", "400", "--sigma", "0.2"]),
        (dict(scene="chain", particles=2, rho=0.1, u=3.0, points=300), ["--scene", "chain", "--particles", "2", "--rho", "0.1", "--u", "3", "--points", "300"]),
        (dict(scene="single", rho=0.1, u=3.0, points=300, aspect=1.5), ["--scene", "single", "--rho", "0.1", "--u", "3", "--points", "300", "--aspect", "1.5"]),
    ],
)
def test_energies_equal_the_cli(cli, kwargs, flags):
    s = tubewrap.solve(**kwargs)
    c = cli_json(cli, *flags)
    assert s.status == c["status"] == "converged"
    for key in ["E", "E_be", "E_ad", "E_te", "wrapped_fraction"]:
        assert abs(s.to_dict()[key] - c[key]) <= SAME * max(1.0, abs(c[key])), key
    assert s.phase == c["phase"] and s.branch == c["branch"]
    assert [b["branch"] for b in s.branches] == [b["branch"] for b in c["branches"]]
    d = s.to_dict()
    assert d["profile"] == c["profile"] and d["densities"] == c["densities"]


def test_the_reference_energy(cli):
    # model.md's converged E_1p = -15.764 at rho = 0.1, u = 3; at 1000 points the grid adds
    # 1.8e-4 (results/convergence/convergence.csv), and the default call is the CLI's.
    s = tubewrap.solve(rho=0.1, u=3)
    assert s.ok and s.status == "converged"
    assert abs(s.E - (-15.764)) < 5e-4
    c = cli_json(cli, "--scene", "single", "--rho", "0.1", "--u", "3")
    assert abs(s.E - c["E"]) <= SAME * abs(c["E"])


def test_arrays_have_the_documented_shapes():
    s = tubewrap.solve(scene="tube", rho=0.1, u=3.0, points=300)
    p = s.profile
    assert p.ndim == 2 and p.shape[1] == 2 and p.shape[0] > 100
    assert np.array_equal(s.r, p[:, 0]) and np.array_equal(s.z, p[:, 1])
    # A tube's period runs from z = -L/2 to L/2 (R), its radius within the particle's.
    assert math.isclose(s.z[-1] - s.z[0], s.L, rel_tol=1e-12)
    d = s.densities
    assert set(d) >= {"e_be", "e_ad", "e"}
    assert all(len(v) == len(p) for v in d.values())
    assert np.allclose(d["e"], d["e_be"] + d["e_ad"] + d.get("e_te", 0.0), atol=1e-12)
    assert [a["name"] for a in s.active] == ["hard_sphere"] and s.active[0]["multiplier"] > 0


def test_repr_is_the_text_view_and_html_renders():
    s = tubewrap.solve(rho=0.1, u=3.0, points=300)
    text = repr(s)
    assert "converged" in text and "-15.7" in text.replace("−", "-")
    assert "<table>" in s._repr_html_()


@pytest.mark.parametrize(
    "kwargs, key",
    [
        (dict(rho=5.0, u=3.0), "rho"),  # out of range
        (dict(rho=0.1, u=-1.0), "u"),  # out of range
        (dict(rho=0.1, u=3.0, points=5), "points"),  # too few
        (dict(scene="chain", rho=0.1, u=3.0), "particles"),  # required for a chain
        (dict(scene="tube", rho=0.1, u=3.0, outer_radius=4.0), "outer_radius"),  # not of this scene
        (dict(u=3.0, range_nm=1.0), "range_nm"),  # needs units
        (dict(rho=0.1, u=3.0, aspect=7.0), "aspect"),  # out of range
        (dict(scene="ring", rho=0.1, u=3.0), "scene"),  # no such scene
    ],
)
def test_refused_inputs_raise_input_error_naming_the_keyword(kwargs, key):
    with pytest.raises(tubewrap.InputError) as e:
        tubewrap.solve(**kwargs)
    assert isinstance(e.value, ValueError)
    assert e.value.key == key, (e.value.key, str(e.value))
    assert e.value.reason and e.value.reason in str(e.value)


def test_units_give_the_tables_physical_twins():
    s = tubewrap.solve(rho=0.1, u=3.0, points=300, units=dict(radius_nm=10.0, kappa_kT=20.0))
    row = s.row
    # Physical columns hold 12 significant digits.
    assert row["E"] == s.E and math.isclose(row["E_kT"], 20.0 * s.E, rel_tol=1e-11)
    assert row["status"] == "converged" and row["rho"] == 0.1


def test_enveloped_is_the_closed_form():
    e = tubewrap.enveloped(rho=0.1, u=3.0)
    # The shell's bending energy is 8π κ (a sphere) up to its offset d*: 8π at d* → 0.
    assert abs(e["bending"] - 8 * math.pi) < 1e-2
    assert e["energy"] == pytest.approx(e["bending"] + e["adhesion"] + e["tension"], abs=1e-12)
    assert tubewrap.solve(rho=0.1, u=3.0, points=300).E_enveloped == pytest.approx(e["energy"], abs=1e-12)


# A pause of this thread longer than this is recorded: far above the loop's own step
# (microseconds) and below the interpreter's switch interval (5 ms).
PAUSE = 1e-3


def test_the_gil_is_released_while_solving():
    # While another thread solves, this one keeps running Python: had the solve held the GIL,
    # this thread would pause for the whole solve. Checked by pauses, not by a speed-up, so it
    # holds on one core or a loaded machine (the OS's time slices are milliseconds, the solve
    # 0.1 s or more); the parallel speed-up itself is `make scaling`'s measurement.
    done, box = threading.Event(), {}

    def work():
        t0 = time.perf_counter()
        box["state"] = tubewrap.solve(rho=0.1, u=3.0, points=2000)
        box["span"] = (t0, time.perf_counter())
        done.set()

    pauses, last = [], time.perf_counter()
    worker = threading.Thread(target=work)
    worker.start()
    while not done.is_set():
        now = time.perf_counter()
        if now - last > PAUSE:
            pauses.append((last, now))
        last = now
    worker.join()
    t0, t1 = box["span"]
    longest = max((min(b, t1) - max(a, t0) for a, b in pauses), default=0.0)
    assert box["state"].ok
    assert longest < (t1 - t0) / 4, f"paused {longest:.3f} s of a {t1 - t0:.3f} s solve"


def test_threads_give_the_serial_numbers():
    # The solver caches its matrix structure per thread: a pool's answers are the serial ones
    # to the last bit.
    work = [dict(rho=0.1, u=2.5 + 0.1 * k, points=500) for k in range(4)]
    serial = [tubewrap.solve(**w).E for w in work]
    with ThreadPoolExecutor(max_workers=2) as pool:
        assert list(pool.map(lambda w: tubewrap.solve(**w).E, work)) == serial


def test_a_failed_state_says_why_and_carries_no_energy():
    # A tolerance no arithmetic reaches: the solver stops at its iteration limit.
    s = tubewrap.solve(rho=0.1, u=3.0, points=300, tol=1e-300)
    assert s.status == "max_iterations" and not s.ok
    assert s.E is None and s.E_be is None and s.wrapped_fraction is None
    assert "iterations" in s.message
    assert s.profile.shape[1] == 2


def test_transitions_are_the_clis(cli):
    frame = tubewrap.transitions(rho=[0.1], points=200)
    out = subprocess.run([str(cli), "transitions", "--rho", "0.1", "--points", "200", "--json"], capture_output=True, text=True, check=True)
    c = json.loads(out.stdout)["transitions"][0]
    assert frame.loc[0, "u_half_lo"] == c["u_half"]["lo"] and frame.loc[0, "u_half_hi"] == c["u_half"]["hi"]
    assert frame.loc[0, "u_half"] == pytest.approx(0.5 * (c["u_half"]["lo"] + c["u_half"]["hi"]), abs=1e-15)
    assert frame.loc[0, "u_jump_absent"] == c["u_jump"]["absent"]
    assert "u_half" in frame.attrs["meaning"]


def test_a_refused_study_names_its_key():
    with pytest.raises(tubewrap.InputError) as e:
        tubewrap.run({"sweep": [{"name": "a", "scene": "single", "rho": [5.0], "u": [3.0], "points": 300}]})
    assert "rho" in e.value.key and e.value.value == "5"


def test_help_names_every_parameter():
    import inspect

    doc = tubewrap.solve.__doc__
    for name in inspect.signature(tubewrap.solve).parameters:
        if name not in ("range_nm", "U_kT_per_nm2", "sigma_mN_per_m"):
            assert f"  {name}:" in doc, name
    # The physical alternatives are named beside the keys they replace.
    assert all(k in doc for k in ("range_nm", "U_kT_per_nm2", "sigma_mN_per_m"))


def test_spontaneous_curvature_is_the_cli_s(cli):
    state = tubewrap.solve(rho=0.1, u=3.0, points=300, spontaneous_curvature=0.2)
    want = cli_json(cli, "--scene", "single", "--rho", "0.1", "--u", "3", "--points", "300",
                    "--spontaneous-curvature", "0.2")
    assert state.E == want["E"] and state.spontaneous_curvature == 0.2
    env = tubewrap.enveloped(rho=0.1, u=3.0, spontaneous_curvature=0.2)
    assert state.E_enveloped == env["energy"]
