"""Bad input raises ValueError with the command line's message, a failed
model slipsearch.ModelError; nothing crashes the interpreter."""

import math
import re
import os
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest

import slipsearch

# Overrides `--set` refuses, as keyword arguments and as `--set` texts.
BAD_SETS = [
    ({"k": -1}, "k=-1"),
    ({"kk": 1}, "kk=1"),
    ({"swing": "sideways"}, "swing=sideways"),
    ({"bezier": [0, 0.5]}, "bezier=[0, 0.5]"),
    ({"f_max": 10.0}, "f_max=10.0"),
    ({"k": "stiff"}, "k=stiff"),
    ({"theta_n": "95deg"}, "theta_n=95deg"),
    ({"rtol": math.nan}, "rtol=nan"),
    ({"d": True}, "d=true"),
]


@pytest.mark.parametrize("kwargs,text", BAD_SETS)
def test_bad_parameters_raise_the_cli_message(cli, kwargs, text):
    with pytest.raises(ValueError) as raised:
        slipsearch.Params(**kwargs)
    done = cli("orbit", "--height", 1.1, "--vel", 0.5, "--set", text, check=False)
    assert done.returncode == 2
    assert done.stderr == f"error: {raised.value}\n"
    # Every call that takes overrides says the same.
    with pytest.raises(ValueError, match=re.escape(str(raised.value))):
        slipsearch.orbit(1.1, 0.5, **kwargs)


def test_bad_parameter_files_raise_value_error(tmp_path):
    missing = tmp_path / "missing.toml"
    with pytest.raises(ValueError, match="cannot read parameter file"):
        slipsearch.Params.from_toml(missing)
    with pytest.raises(ValueError, match="is a directory"):
        slipsearch.Params.from_toml(tmp_path)
    broken = tmp_path / "broken.toml"
    broken.write_text("k = = 3\n")
    with pytest.raises(ValueError, match="is not valid TOML"):
        slipsearch.Params.from_toml(broken)
    nested = tmp_path / "nested.toml"
    nested.write_text("[model]\nk = 3\n")
    with pytest.raises(ValueError):
        slipsearch.Params.from_toml(nested)


BAD_CALLS = [
    ("orbit height nan", lambda: slipsearch.orbit(math.nan, 0.5), "height must be a finite"),
    ("orbit height below l0", lambda: slipsearch.orbit(0.3, 0.5), "not above the touchdown"),
    ("orbit height text", lambda: slipsearch.orbit("tall", 0.5), "height must be a number"),
    ("orbit vel None", lambda: slipsearch.orbit(1.1, None), "vel must be a number"),
    ("orbit jacobian", lambda: slipsearch.orbit(1.1, 0.5, jacobian="guess"), "not a method"),
    ("orbit exact rigid", lambda: slipsearch.orbit(1.1, 0.5, plant="rigid", jacobian="exact"),
     "no exact Jacobian"),
    ("orbit plant", lambda: slipsearch.orbit(1.1, 0.5, plant="pogo"), "not a plant"),
    ("orbit conservative", lambda: slipsearch.orbit(1.1, 0.5, d=0, f_min=0, f_max=0),
     "conservative"),
    ("orbit params", lambda: slipsearch.orbit(1.1, 0.5, params=42), "params must be"),
    ("step u text", lambda: slipsearch.step(1.1, 0.5, "steep"), "not an angle"),
    ("step u inf", lambda: slipsearch.step(1.1, 0.5, math.inf), "u must be a finite"),
    ("step z nan", lambda: slipsearch.step(math.nan, 0.5, 0.0), "z must be a finite"),
    ("table empty", lambda: slipsearch.table([], [0.0]), "it is empty"),
    ("table decreasing", lambda: slipsearch.table([1.1, 1.0], [0.0]), "strictly increasing"),
    ("table below l0", lambda: slipsearch.table([0.2, 1.0], [0.0]), "not above the touchdown"),
    ("table nan", lambda: slipsearch.table([1.0], [math.nan]), "finite"),
    ("table range", lambda: slipsearch.table("1:0:0.1", [0.0]), "inverted"),
    ("table step", lambda: slipsearch.table("1:2:0", [0.0]), "step must be > 0"),
    ("table text", lambda: slipsearch.table(["a"], [0.0]), "heights must be a number"),
    ("table object", lambda: slipsearch.table(object(), [0.0]), "heights must be"),
    ("table threads 0", lambda: slipsearch.table([1.1], [0.0], threads=0), "threads must be"),
    ("table threads big", lambda: slipsearch.table([1.1], [0.0], threads=5000), "threads must"),
    ("table threads float", lambda: slipsearch.table([1.1], [0.0], threads=1.5), "threads must"),
    ("table too large", lambda: slipsearch.table("1:2:0.0001", "0:1:0.001"), "force=True"),
    ("sim push", lambda: slipsearch.sim(1.1, push="hard"), "push `hard` is not"),
    ("sim push tuple", lambda: slipsearch.sim(1.1, push=(10, 3)), "push"),
    ("sim dim", lambda: slipsearch.sim(1.1, dim=4), "dim must be"),
    ("sim vel_y planar", lambda: slipsearch.sim(1.1, vel_y=0.2), "3-D"),
    ("sim height", lambda: slipsearch.sim(0.3), "not above the touchdown"),
    ("sim duration", lambda: slipsearch.sim(1.1, duration=-1), "duration"),
    ("sim step", lambda: slipsearch.sim(1.1, step="up"), "step `up`"),
    ("sim high step", lambda: slipsearch.sim(1.1, step="0.9m@0.5m"), "highest ground"),
    ("sim noise", lambda: slipsearch.sim(1.1, noise="loud"), "noise"),
    ("sim lag_model", lambda: slipsearch.sim(1.1, lag_model="slow"), "lag_model must be a number"),
    ("sim lag_model negative", lambda: slipsearch.sim(1.1, lag_model=-0.01), "lag model"),
    ("sim u_max", lambda: slipsearch.sim(1.1, u_max="wide"), "not an angle"),
    ("sim rate", lambda: slipsearch.sim(1.1, rate=0), "rate"),
    ("sim gains", lambda: slipsearch.sim(1.1, gains="mine"), "not a map"),
    ("sim seed", lambda: slipsearch.sim(1.1, seed=-1), "seed"),
    ("sim table missing", lambda: slipsearch.sim(1.1, table="/nonexistent/gains.csv"), "gains"),
    ("branch same ends", lambda: slipsearch.continue_branch("k", 5000, 5000, height=1.1, vel=0.5),
     "two different values"),
    ("branch param", lambda: slipsearch.continue_branch("stiffness", 5000, 4000, height=1.1,
                                                        vel=0.5), "stiffness"),
    ("branch no vel", lambda: slipsearch.continue_branch("k", 5000, 4000, height=1.1),
     "vel is needed"),
    ("branch bad end", lambda: slipsearch.continue_branch("k", 5000, -10, height=1.1, vel=0.5),
     "end: parameter `k`"),
    ("branch ds", lambda: slipsearch.continue_branch("k", 5000, 4000, height=1.1, vel=0.5,
                                                     ds=-1), "ds -1 must be > 0"),
    ("branch points", lambda: slipsearch.continue_branch("k", 5000, 4000, height=1.1, vel=0.5,
                                                         max_points=1), "at least 2"),
    ("branch model", lambda: slipsearch.continue_branch("k", 5000, 4000, model="x"),
     "not a model"),
    ("branch canonical k", lambda: slipsearch.continue_branch(
        "attack_deg", 69, 66, model="seyfarth2003", k=6000), "published parameter set"),
    ("branch canonical angle", lambda: slipsearch.continue_branch(
        "attack_deg", 69, 95, model="seyfarth2003"), "between 0 and 90"),
    ("gain table missing", lambda: slipsearch.GainTable.load("/nonexistent/gains.csv"), "gains"),
]


@pytest.mark.parametrize("name,call,words", BAD_CALLS, ids=[c[0] for c in BAD_CALLS])
def test_bad_input_raises_value_error(name, call, words):
    with pytest.raises(ValueError) as raised:
        call()
    assert words in str(raised.value)


def test_a_failed_model_raises_model_error():
    # The leg touches down so flat that the mass reaches the ground in stance.
    with pytest.raises(slipsearch.ModelError, match="reached the ground in stance"):
        slipsearch.step(1.1, 0.5, 1.5)
    assert issubclass(slipsearch.ModelError, RuntimeError)
    assert not issubclass(slipsearch.ModelError, ValueError)


def test_a_bad_look_up_raises_value_error(tmp_path):
    path = tmp_path / "gains.csv"
    path.write_text("h_d,v_d\n1,2\n")
    with pytest.raises(ValueError):
        slipsearch.GainTable.load(path)


def test_the_interpreter_survives_every_bad_input():
    """Every bad call of BAD_CALLS in a fresh interpreter, which must end
    normally (no abort, no panic escaping as a crash)."""
    code = textwrap.dedent(
        """
        import sys
        sys.path.insert(0, %r)
        import test_errors
        n = 0
        for name, call, _ in test_errors.BAD_CALLS:
            try:
                call()
            except ValueError:
                n += 1
        print(n)
        """
        % os.path.dirname(__file__)
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=600)
    assert done.returncode == 0, done.stderr
    assert int(done.stdout) == len(BAD_CALLS)


GRID = ("0.6:1.6:0.01", "-1:1:0.02")  # 101 x 101 cells: about 20 s on one thread


def test_a_table_releases_the_gil():
    """Python code runs while a table is solved on another thread."""
    ticks = 0
    worker = threading.Thread(target=slipsearch.table, args=("1.0:1.2:0.02", "-1:1:0.05"),
                              kwargs={"threads": 1})
    worker.start()
    start = time.perf_counter()
    while worker.is_alive():
        ticks += 1
        time.sleep(0)
    elapsed = time.perf_counter() - start
    worker.join()
    # The solve takes a second or so; without the GIL released this loop
    # would not run while it does.
    assert elapsed > 0.2 and ticks > 1000, (elapsed, ticks)


def test_ctrl_c_stops_a_long_table():
    """SIGINT during a table raises KeyboardInterrupt at once, in a child
    interpreter so the test runner's own signal handling is untouched."""
    code = textwrap.dedent(
        """
        import os, signal, threading, time, slipsearch
        threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
        start = time.perf_counter()
        try:
            slipsearch.table(%r, %r, threads=1)
            print("finished", time.perf_counter() - start)
        except KeyboardInterrupt:
            print("interrupted", time.perf_counter() - start)
        """
        % GRID
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=600)
    assert done.returncode == 0, done.stderr
    word, seconds = done.stdout.split()
    assert word == "interrupted"
    # One chunk of two rows at most after the signal.
    assert float(seconds) < 2.0
