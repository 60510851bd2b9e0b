"""The Python module against the command line: the same engine, the same numbers, bit for bit.

Run by CTest (Python.Pytest) with PYTHONPATH=build/python, ARMTUNE_BIN the CLI
binary, the source tree as working folder.
"""
import json
import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import armtune

BIN = os.environ.get("ARMTUNE_BIN", "build/armtune")


def cli_json(*args, tmp):
    out = subprocess.run([BIN, *args, "--json", "--out", str(tmp)], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


@pytest.mark.parametrize("problem", ["problems/set1.toml", "problems/set2.toml", "problems/planar3.toml"])
@pytest.mark.parametrize("controller", ["pid", "pid-smc"])
def test_simulate_metrics_equal_the_cli_bit_for_bit(problem, controller, tmp_path):
    p = armtune.Problem.load(problem)
    run = p.simulate(controller=controller)
    cli = cli_json("simulate", "--problem", problem, "--controller", controller, tmp=tmp_path / "s")
    # JSON doubles round-trip exactly, so == is bit-for-bit equality.
    assert run["metrics"] == cli["metrics"]
    assert run["rhs_evals"] == cli["rhs_evals"]
    n = p.joints
    assert run["q"].shape == (len(run["t"]), n) and run["tau"].shape == run["q"].shape
    assert run["t"][0] == 0.0


def test_the_time_series_are_the_cli_trajectory(tmp_path):
    p = armtune.Problem.paper_set(2)
    run = p.simulate(controller="pid")
    subprocess.run([BIN, "simulate", "--set", "2", "--controller", "pid", "--out", str(tmp_path)], check=True,
                   capture_output=True)
    csv = np.loadtxt(tmp_path / "trajectory-pid.csv", delimiter=",", skiprows=1)
    # The CSV holds 10 significant digits.
    np.testing.assert_allclose(csv[:, 3:5], run["q"], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(csv[:, 7:9], run["tau"], rtol=1e-9, atol=1e-9)


def test_evaluate_on_200_rows_equals_200_single_simulations():
    p = armtune.Problem.paper_set(2)
    names = p.decision_names("pid")
    assert names[:3] == ["Kp1", "Kd1", "Ki1"]
    rng = np.random.default_rng(7)
    start = np.log10([30, 12, 20, 32, 22, 30])  # the paper's gains in the log10 search space
    x = start + rng.uniform(-0.3, 0.3, size=(200, len(names)))
    ev = p.evaluate(x, controller="pid", threads=2)
    for k in range(200):
        gains = p.decode(x[k], controller="pid")
        np.testing.assert_allclose(gains["kp"], [10 ** x[k][0], 10 ** x[k][3]], rtol=1e-14)
        run = p.simulate(gains=gains, controller="pid")
        if run["metrics"] is None:
            assert not ev["completed"][k]
            continue
        assert ev["ise"][k] == run["metrics"]["ise"]
        for key in ("peak_torque", "chattering_tv", "iae", "itae", "control_energy", "max_error", "overshoot_pct"):
            assert ev[key][k] == run["metrics"][key], key
    assert ev["feasible"].dtype == bool and ev["cost"].shape == (200,)


def test_tune_gives_the_cli_tuned_gains_exactly(tmp_path):
    p = armtune.Problem.paper_set(2)
    rep = p.tune(controller="pid", max_evals=60, seed=3, threads=2)
    cli = cli_json("tune", "--set", "2", "--controller", "pid", "--max-evals", "60", "--seed", "3", "--threads", "2",
                   tmp=tmp_path / "t")
    assert rep["gains"]["tuned"] == cli["gains"]["tuned"]
    assert rep["metrics"] == cli["metrics"]
    # and the report written from Python verifies
    p.tune(controller="pid", max_evals=60, seed=3, threads=2, out=str(tmp_path / "py"))
    assert armtune.verify(str(tmp_path / "py" / "report.json")) == []


def test_compare_equals_the_cli(tmp_path):
    p = armtune.Problem.paper_set(2)
    rep = p.compare(scenarios=["nominal", "torque-limit"], threads=2)
    cli = cli_json("compare", "--set", "2", "--scenarios", "nominal,torque-limit", "--threads", "2",
                   "--tuned", "results/set2/tune-pid-smc/report.json", tmp=tmp_path / "c")
    with_tuned = p.compare(tuned=["results/set2/tune-pid-smc/report.json"], scenarios=["nominal", "torque-limit"],
                           threads=2)
    assert with_tuned["scenarios"] == cli["scenarios"]
    assert len(rep["rows"]) == 2


def test_a_pareto_front_equals_the_cli_front_csv(tmp_path):
    p = armtune.Problem.paper_set(2)
    rep = p.pareto(pop=16, gens=3, cross_check=False, threads=2)
    subprocess.run([BIN, "pareto", "--set", "2", "--pop", "16", "--gens", "3", "--no-check", "--threads", "2",
                    "--out", str(tmp_path)], check=True, capture_output=True)
    with open(tmp_path / "front.csv") as f:
        header = f.readline().strip().split(",")
    csv = np.loadtxt(tmp_path / "front.csv", delimiter=",", skiprows=1, usecols=range(len(header) - 1), ndmin=2)
    cols = [header.index("objective_ise"), header.index("objective_peak_torque")]
    np.testing.assert_array_equal(np.round(csv[:, cols], 6), np.round(rep["front_objectives"], 6))
    with open(tmp_path / "front.json") as f:
        front = json.load(f)
    assert [pt["objectives"] for pt in front["front"]] == [pt["objectives"] for pt in rep["front"]]


def test_bad_input_raises_input_error_with_the_cli_message(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(open("problems/set2.toml").read().replace("[robot]", "[robot]\nmass = 3"))
    with pytest.raises(armtune.InputError) as e:
        armtune.Problem.load(str(bad))
    assert isinstance(e.value, ValueError)
    cli = subprocess.run([BIN, "simulate", "--problem", str(bad), "--out", str(tmp_path / "o")], capture_output=True,
                         text=True)
    assert cli.returncode == 2
    assert str(e.value) in cli.stderr
    with pytest.raises(armtune.InputError):
        armtune.Problem.paper_set(2).simulate(gains={"kp": [1, 2, 3]}, controller="pid")


def test_ctrl_c_during_a_long_tune_raises_keyboard_interrupt_within_a_second():
    p = armtune.Problem.load("problems/puma560.toml")
    timer = threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    t0 = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        p.tune(controller="pid", max_evals=100000, threads=2)
    assert time.monotonic() - t0 < 1.0 + 1.0


def test_help_is_useful():
    assert "simulate" in armtune.Problem.simulate.__doc__
    assert "InputError" in armtune.__doc__


def test_the_example_runs_and_draws_both_figures(tmp_path):
    env = dict(os.environ, MPLBACKEND="Agg")
    subprocess.run([sys.executable, "examples/python/tune_and_plot.py", str(tmp_path)], check=True, env=env,
                   capture_output=True, timeout=600)
    assert (tmp_path / "response.png").stat().st_size > 1000
    assert (tmp_path / "front.png").stat().st_size > 1000


def test_the_command_line_ranges_apply_to_the_module():
    p = armtune.Problem.paper_set(2)
    for kwargs in ({"max_evals": -5}, {"max_evals": 10**9}, {"threads": -3}, {"threads": 5000}, {"seed": -2}):
        with pytest.raises(armtune.InputError):
            p.tune(**kwargs)
    with pytest.raises(armtune.InputError):
        p.compare(threads=5000)
    with pytest.raises(armtune.InputError):
        p.evaluate(np.zeros((1, len(p.decision_names()))), threads=-7)
    with pytest.raises(armtune.InputError):
        p.pareto(pop=4)


def test_decode_refuses_nan_and_no_matrix_may_be_complex():
    p = armtune.Problem.paper_set(2)
    n = len(p.decision_names())
    x = np.full(n, 1.0)
    x[1] = np.nan
    with pytest.raises(armtune.InputError, match="not a finite number"):
        p.decode(x)
    with pytest.raises(armtune.InputError, match="real numbers"):
        p.decode(np.full(n, 1.0 + 2.0j))
    with pytest.raises(armtune.InputError, match="real numbers"):
        p.evaluate(np.full((2, n), 1.0 + 0.5j))
    assert p.decode(np.full(n, 1.0))  # a real vector still decodes


def test_a_pareto_result_holds_every_key_of_front_json(tmp_path):
    p = armtune.Problem.paper_set(2)
    rep = p.pareto(pop=16, gens=2, cross_check=False, threads=2, out=str(tmp_path / "p"))
    with open(tmp_path / "p" / "front.json") as f:
        front = json.load(f)
    assert set(front) <= set(rep)


def test_a_settling_objective_on_a_sine_gets_the_cli_error(tmp_path):
    p = armtune.Problem.load("problems/set2-sine.toml")
    with pytest.raises(armtune.InputError) as e:
        p.pareto(objectives=["ise", "settling_time"], pop=16, gens=2)
    cli = subprocess.run([BIN, "pareto", "--problem", "problems/set2-sine.toml", "--objectives", "ise,settling_time",
                          "--out", str(tmp_path / "o")], capture_output=True, text=True)
    assert cli.returncode == 2
    # the same rule, the same words: only the flag's spelling differs
    assert str(e.value).replace("objectives:", "--objectives:", 1) in cli.stderr


def _log_from_simulate(folder, out_csv, joints):
    """A robot log (t, q, tau) cut from a simulate trajectory: the closed-loop run as the robot's record."""
    import csv
    with open(folder / "trajectory-pid-smc.csv") as f:
        rows = list(csv.reader(f))
    head = rows[0]
    cols = [head.index("t")] + [head.index(f"q{j}") for j in range(1, joints + 1)] + \
           [head.index(f"tau{j}") for j in range(1, joints + 1)]
    with open(out_csv, "w") as f:
        f.write(",".join(["t"] + [f"q{j}" for j in range(1, joints + 1)] + [f"tau{j}" for j in range(1, joints + 1)]) + "\n")
        for r in rows[1:]:
            f.write(",".join(r[c] for c in cols) + "\n")


def test_identify_gives_the_cli_numbers(tmp_path):
    sim = subprocess.run([BIN, "simulate", "--problem", "problems/planar3.toml", "--mode", "sampled",
                          "--sample-time", "0.001", "--out", str(tmp_path / "s"), "--no-figures"],
                         capture_output=True, text=True)
    assert sim.returncode == 0, sim.stderr
    _log_from_simulate(tmp_path / "s", tmp_path / "log.csv", 3)
    cli = subprocess.run([BIN, "identify", "--problem", "problems/planar3.toml", "--log", str(tmp_path / "log.csv"),
                          "--out", str(tmp_path / "id"), "--no-figures"], capture_output=True, text=True)
    assert cli.returncode == 0, cli.stderr
    with open(tmp_path / "id" / "report.json") as f:
        want = json.load(f)
    got = armtune.Problem.load("problems/planar3.toml").identify(str(tmp_path / "log.csv"))
    assert [b["value"] for b in got["base_parameters"]] == [b["value"] for b in want["base_parameters"]]
    assert got["validation_rms"] == want["validation_rms"]
    assert got["condition_number"] == want["condition_number"]
    assert [c["value"] for c in got["consistent"]["parameters"]] == [c["value"] for c in want["consistent"]["parameters"]]


def test_identify_refuses_the_built_in_arm_as_the_cli_does(tmp_path):
    with pytest.raises(armtune.InputError) as e:
        armtune.Problem.load("problems/set2.toml").identify(str(tmp_path / "none.csv"))
    assert "set2-urdf.toml" in str(e.value)
