"""The robustness maps (basin, push_limit, viability) against the command
line's, bit for bit: its CSV files (every digit) and its JSON; the same
maps on 1 and 2 threads; bad input refused with the command line's
message."""

import csv
import math
import re

import numpy as np
import pytest

import slipsearch

# A 3 x 3 basin with recovered cells and two kinds of failure (timeout,
# leg_angle_limit), small enough to run in well under a second.
TARGET = (1.1, 0.5)
Z0 = [0.7, 1.1, 1.6]
VX0 = [-1.0, 0.5, 2.5]

BASIN_FLOATS = ("z0", "vx0", "z_last", "vx_last", "max_compression", "t_end")


def _read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="module")
def cli_basin(cli, tmp_path_factory):
    out = tmp_path_factory.mktemp("basin") / "basin.csv"
    cli("basin", "--height", TARGET[0], "--vel", TARGET[1], "--z", ",".join(map(repr, Z0)),
        "--vx", ",".join(map(repr, VX0)), "--out", out, "--threads", 2)
    return _read_csv(out)


@pytest.fixture(scope="module")
def basin():
    return slipsearch.basin(*TARGET, Z0, VX0, threads=2)


def test_basin_equals_the_cli_csv(basin, cli_basin):
    assert len(cli_basin) == len(Z0) * len(VX0)
    for k, row in enumerate(cli_basin):
        i, j = divmod(k, len(VX0))
        for name in BASIN_FLOATS:
            # Every digit: the CSV's shortest round-trip text reads back exactly.
            assert basin[name][i, j] == float(row[name]), (name, i, j)
        assert basin["recovered"][i, j] == (row["recovered"] == "true")
        assert basin["hops"][i, j] == (int(row["hops"]) if row["hops"] else -1)
        assert basin["reason"][i, j] == row["reason"]
        assert basin["apexes"][i, j] == int(row["apexes"])
    # The grid is the one asked for, z0 outer.
    assert basin["z0"][:, 0].tolist() == Z0 and basin["vx0"][0].tolist() == VX0
    # The grid reaches a failure as well as recoveries (the comparison
    # covers both kinds of row).
    assert basin["recovered"].any() and not basin["recovered"].all()


def test_basin_shapes_and_dtypes(basin):
    assert set(basin) == {"z0", "vx0", "recovered", "hops", "reason", "apexes", "z_last",
                          "vx_last", "max_compression", "t_end"}
    for name, a in basin.items():
        assert a.shape == (len(Z0), len(VX0)), name
    assert basin["recovered"].dtype == bool
    assert basin["hops"].dtype == np.int64 and basin["apexes"].dtype == np.int64
    assert basin["reason"].dtype == object
    assert all(basin[n].dtype == np.float64 for n in BASIN_FLOATS)
    # A cell has a reason exactly when it did not recover (the CSV's rule).
    assert ((basin["reason"] == "") == basin["recovered"]).all()


def test_basin_on_one_thread_equals_two(basin):
    one = slipsearch.basin(*TARGET, Z0, VX0, threads=1)
    for name in basin:
        assert np.array_equal(one[name], basin[name]), name


def test_basin_range_text_and_hops_equal_the_cli(cli, tmp_path):
    out = tmp_path / "b.csv"
    cli("basin", "--height", 1.1, "--vel", 0.0, "--z", "1.0:1.2:0.1", "--vx", "0",
        "--hops", 1, "--out", out, "--set", "k=5500")
    rows = _read_csv(out)
    mine = slipsearch.basin(1.1, 0.0, "1.0:1.2:0.1", "0", hops=1, k=5500)
    assert mine["z0"].shape == (3, 1)
    assert [float(r["z0"]) for r in rows] == mine["z0"].ravel().tolist()
    assert [r["recovered"] == "true" for r in rows] == mine["recovered"].ravel().tolist()
    assert [float(r["z_last"]) for r in rows] == mine["z_last"].ravel().tolist()


PHASES = [0.0, 0.5]


def test_push_limit_equals_the_cli_json(cli_json):
    mine = slipsearch.push_limit(*TARGET, PHASES, threads=2)
    theirs = cli_json("push-limit", "--height", TARGET[0], "--vel", TARGET[1],
                      "--phases", ",".join(map(repr, PHASES)), "--threads", 2)
    assert mine == theirs
    assert [p["phase"] for p in mine["points"]] == PHASES
    # Each limit is bracketed by a failing force within the resolution.
    for p in mine["points"]:
        assert 0 < p["min_failing"] - p["max_force"] <= 0.1


def test_push_limit_options_equal_the_cli_json(cli_json):
    mine = slipsearch.push_limit(1.1, 0.3, "0.2:0.6:0.4", push_duration=0.05,
                                 direction="backward", u_max="18deg", threads=1)
    theirs = cli_json("push-limit", "--height", 1.1, "--vel", 0.3, "--phases", "0.2:0.6:0.4",
                      "--push-duration", 0.05, "--direction", "backward", "--u-max", "18deg",
                      "--threads", 1)
    assert mine == theirs


def test_push_limit_on_one_thread_equals_two():
    one = slipsearch.push_limit(*TARGET, PHASES, threads=1)
    two = slipsearch.push_limit(*TARGET, PHASES, threads=2)
    assert one == two


# A grid on which the kernel is a proper subset (18 of 54 states, the fixed
# point after 4 iterations): few angles in a narrow limit.
VIAB = dict(z="0.6:1.6:0.2", vx="-3:5:1", angles="-0.05:0.05:0.05", u_max=0.1)


def test_viability_equals_the_cli(cli_json, tmp_path):
    out = tmp_path / "kernel.csv"
    mine = slipsearch.viability(1.1, VIAB["z"], VIAB["vx"], angles=VIAB["angles"],
                                u_max=VIAB["u_max"], threads=2)
    theirs = cli_json("viability", "--height", 1.1, "--z", VIAB["z"], "--vx", VIAB["vx"],
                      "--angles", VIAB["angles"], "--u-max", VIAB["u_max"], "--threads", 2,
                      "--out", out)
    kernel = mine.pop("kernel")
    # Everything but the wall-clock time.
    mine.pop("seconds")
    theirs.pop("seconds")
    assert mine == theirs
    rows = _read_csv(out)
    assert kernel.dtype == bool and kernel.shape == (6, 9)
    assert [r["viable"] == "true" for r in rows] == kernel.ravel().tolist()
    # The counts describe the kernel returned.
    assert mine["viable"] == kernel.sum() and mine["states"] == kernel.size
    assert 0 < mine["viable"] < mine["states"]


def test_viability_default_angles_equal_the_cli(cli_json):
    mine = slipsearch.viability(1.1, [1.0, 1.1], [0.0, 0.5], u_max="15deg", threads=1)
    theirs = cli_json("viability", "--height", 1.1, "--z", "1.0,1.1", "--vx", "0.0,0.5",
                      "--u-max", "15deg", "--threads", 1)
    assert mine["angles"] == theirs["angles"] == 41
    assert mine["u_max"] == theirs["u_max"] == math.radians(15)
    for key in ("viable", "iterations", "fraction"):
        assert mine[key] == theirs[key]


def test_viability_on_one_thread_equals_two():
    args = (1.1, VIAB["z"], VIAB["vx"])
    kw = dict(angles=VIAB["angles"], u_max=VIAB["u_max"])
    one = slipsearch.viability(*args, threads=1, **kw)
    two = slipsearch.viability(*args, threads=2, **kw)
    assert np.array_equal(one["kernel"], two["kernel"])
    assert one["iterations"] == two["iterations"]


def _python_names(text):
    """A message of the command line with its flags spelt as the package's
    keywords: `--push-duration` as `push_duration`."""
    return re.sub(r"--([a-z][a-z-]*)", lambda m: m.group(1).replace("-", "_"), text)


# (the call, the same request on the command line)
SAME_MESSAGE = [
    (lambda: slipsearch.basin(0.3, 0.5, Z0, VX0),
     ["basin", "--height", 0.3, "--vel", 0.5, "--z", "0.7", "--vx", "0"]),
    (lambda: slipsearch.basin(1.1, 0.5, [0.2, 1.1], VX0),
     ["basin", "--height", 1.1, "--vel", 0.5, "--z", "0.2,1.1", "--vx", "0"]),
    (lambda: slipsearch.basin(1.1, 0.5, Z0, VX0, hops=1001),
     ["basin", "--height", 1.1, "--vel", 0.5, "--z", "1.1", "--vx", "0", "--hops", 1001]),
    (lambda: slipsearch.basin(1.1, 0.5, "1.2:1.0:0.1", VX0),
     ["basin", "--height", 1.1, "--vel", 0.5, "--z", "1.2:1.0:0.1", "--vx", "0"]),
    (lambda: slipsearch.basin(1.1, 0.5, Z0, [0.5, 0.4]),
     ["basin", "--height", 1.1, "--vel", 0.5, "--z", "1.1", "--vx", "0.5,0.4"]),
    (lambda: slipsearch.push_limit(1.1, 0.5, [0.5], push_duration=-1.0),
     ["push-limit", "--height", 1.1, "--vel", 0.5, "--phases", "0.5", "--push-duration", -1.0]),
    (lambda: slipsearch.push_limit(1.1, 0.5, [0.5, 1.0]),
     ["push-limit", "--height", 1.1, "--vel", 0.5, "--phases", "0.5,1.0"]),
    (lambda: slipsearch.viability(1.1, Z0, VX0, u_max=2.0),
     ["viability", "--height", 1.1, "--z", "0.7", "--vx", "0", "--u-max", 2.0]),
    (lambda: slipsearch.viability(1.1, Z0, VX0, angles=[0.0, 0.4]),
     ["viability", "--height", 1.1, "--z", "0.7", "--vx", "0", "--angles", "0.0,0.4"]),
]


@pytest.mark.parametrize("call,args", SAME_MESSAGE)
def test_bad_input_raises_the_cli_message(cli, tmp_path, call, args):
    with pytest.raises(ValueError) as raised:
        call()
    if args[0] == "basin":
        args = [*args, "--out", tmp_path / "basin.csv"]
    done = cli(*args, check=False)
    assert done.returncode == 2
    assert str(raised.value) == _python_names(done.stderr.removeprefix("error: ").strip())


BAD_CALLS = [
    (lambda: slipsearch.basin(1.1, math.nan, Z0, VX0), "vel must be a finite"),
    (lambda: slipsearch.basin(1.1, 0.5, Z0, VX0, plant="pogo"), "not a plant"),
    (lambda: slipsearch.basin(1.1, 0.5, Z0, VX0, gains="mine"), "not a map"),
    (lambda: slipsearch.basin(1.1, 0.5, Z0, VX0, hops=-1), "hops must be a whole number"),
    (lambda: slipsearch.basin(1.1, 0.5, Z0, VX0, threads=0), "threads must be from 1"),
    (lambda: slipsearch.basin(1.1, 0.5, Z0, VX0, u_max="wide"), "not an angle"),
    (lambda: slipsearch.basin(1.1, 0.5, Z0, VX0, rate=-5), "rate"),
    (lambda: slipsearch.basin(1.1, 0.5, "tall", VX0), "z"),
    (lambda: slipsearch.basin(1.1, 0.5, Z0, VX0, table="x.csv", gains="slip"),
     "leave out gains or table"),
    (lambda: slipsearch.basin(1.1, 0.5, Z0, VX0, k=-1), "k"),
    (lambda: slipsearch.push_limit(1.1, 0.5, [0.5], direction="up"), "not a direction"),
    (lambda: slipsearch.push_limit(1.1, 0.5, [-0.1]), "in [0, 1)"),
    (lambda: slipsearch.viability(1.1, Z0, VX0, u_max="wide"), "is not an angle in (0"),
    (lambda: slipsearch.viability(math.inf, Z0, VX0), "height must be a finite"),
    (lambda: slipsearch.viability(1.1, [], VX0), "it is empty"),
]


@pytest.mark.parametrize("call,message", BAD_CALLS)
def test_bad_input_raises_value_error(call, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        call()


def test_a_missing_table_raises_value_error(tmp_path):
    with pytest.raises(ValueError, match="missing.csv"):
        slipsearch.basin(1.1, 0.5, Z0, VX0, table=tmp_path / "missing.csv")


def test_a_loop_without_a_steady_hop_raises_model_error_with_the_cli_message(cli):
    # At 3 m/s with the touchdown angle held within 0.05 rad the undisturbed
    # run falls before a push can be placed: valid input, a failed model.
    with pytest.raises(slipsearch.ModelError) as raised:
        slipsearch.push_limit(1.1, 3.0, [0.5], u_max=0.05)
    done = cli("push-limit", "--height", 1.1, "--vel", 3.0, "--phases", "0.5", "--u-max", 0.05,
               check=False)
    assert done.returncode == 1
    assert "fewer than the 4 a push is placed with" in str(raised.value)
    assert done.stderr.strip().endswith(str(raised.value))


def test_basin_and_push_limit_on_a_table_equal_the_cli(cli, cli_json, tmp_path):
    table = tmp_path / "gains.csv"
    cli("table", "--heights", "1.0:1.2:0.1", "--vels", "0:1:0.5", "--out", table)
    out = tmp_path / "basin.csv"
    cli("basin", "--height", 1.1, "--vel", 0.5, "--z", "1.0,1.2", "--vx", "0.2,0.8",
        "--table", table, "--out", out)
    rows = _read_csv(out)
    for given in (table, slipsearch.GainTable.load(table)):
        mine = slipsearch.basin(1.1, 0.5, [1.0, 1.2], [0.2, 0.8], table=given)
        for name in BASIN_FLOATS:
            assert [float(r[name]) for r in rows] == mine[name].ravel().tolist(), name
    mine = slipsearch.push_limit(1.1, 0.5, [0.25], table=table)
    assert mine == cli_json("push-limit", "--height", 1.1, "--vel", 0.5, "--phases", "0.25",
                            "--table", table)
