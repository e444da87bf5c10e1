"""The package's values against the command line's, bit for bit: its JSON
(shortest round-trip floats, which Python reads back exactly) and its CSV
files (every digit)."""

import csv
import json
import math
import pathlib

import numpy as np
import pytest

import slipsearch


def test_orbit_equals_the_cli_json(cli_json):
    assert slipsearch.orbit(1.1, 0.5).to_dict() == cli_json("orbit", "--height", 1.1, "--vel", 0.5)


def test_orbit_with_overrides_equals_the_cli_with_set(cli_json):
    mine = slipsearch.orbit(1.2, -0.3, k=6000, d=20, theta_n="1deg", jacobian="exact")
    theirs = cli_json(
        "orbit", "--height", 1.2, "--vel", -0.3, "--set", "k=6000", "--set", "d=20",
        "--set", "theta_n=1deg", "--jacobian", "exact",
    )
    assert mine.to_dict() == theirs
    # The attributes are the JSON's keys.
    assert mine.A == theirs["A"] and mine.J == theirs["J"]
    assert (mine.z_star, mine.u_star, mine.K, mine.t_stance) == (
        theirs["z_star"], theirs["u_star"], theirs["K"], theirs["t_stance"]
    )


def test_orbit_of_the_rigid_plant_equals_the_cli(cli_json):
    mine = slipsearch.orbit(1.1, 0.3, plant="rigid", stance_attitude="track")
    theirs = cli_json("orbit", "--height", 1.1, "--vel", 0.3, "--plant", "rigid",
                      "--stance-attitude", "track")
    assert mine.to_dict() == theirs


def test_params_file_equals_the_cli_params_file(cli_json, tmp_path):
    path = tmp_path / "p.toml"
    path.write_text("k = 5500\nf_max = 23.5\n")
    p = slipsearch.Params.from_toml(path, d=12)
    mine = slipsearch.orbit(1.15, 0.4, p)
    theirs = cli_json("orbit", "--height", 1.15, "--vel", 0.4, "--params", path, "--set", "d=12")
    assert mine.to_dict() == theirs


def test_step_equals_the_cli_json(cli_json):
    mine = slipsearch.step(1.1, 0.5, "2deg", height=1.15)
    theirs = cli_json("map", "--z", 1.1, "--vel", 0.5, "--u", "2deg", "--height", 1.15)
    assert mine.to_dict() == theirs
    # The angle in radians gives the same step.
    assert slipsearch.step(1.1, 0.5, theirs["u"], height=1.15) == mine
    # Without a height the controller aims at the start's.
    assert slipsearch.step(1.1, 0.5, 0.04).to_dict() == cli_json(
        "map", "--z", 1.1, "--vel", 0.5, "--u", 0.04
    )


def test_params_toml_equals_the_cli_params(cli):
    mine = slipsearch.Params(k=6000, swing="hold", bezier=[0, 0.3, 1]).to_toml()
    theirs = cli("params", "--set", "k=6000", "--set", "swing=hold",
                 "--set", "bezier=[0, 0.3, 1]").stdout
    assert mine == theirs


HEIGHTS = [0.6, 1.1]
VELS = [-1.5, 0.0, 1.5, 3.0, 4.5]


@pytest.fixture(scope="module")
def cli_table(cli, tmp_path_factory):
    """The CLI's table over HEIGHTS x VELS: (rows of the CSV, sidecar)."""
    out = tmp_path_factory.mktemp("table") / "gains.csv"
    cli("table", "--heights", ",".join(map(repr, HEIGHTS)), "--vels", ",".join(map(repr, VELS)),
        "--out", out, "--threads", 2)
    with open(out, newline="") as f:
        rows = list(csv.DictReader(f))
    return rows, json.loads(out.with_suffix(".json").read_text()), out


def test_table_equals_the_cli_csv(cli_table):
    rows, sidecar, _ = cli_table
    t = slipsearch.table(HEIGHTS, VELS)
    assert len(rows) == len(HEIGHTS) * len(VELS)
    flat = {name: a.ravel() for name, a in t.items()}
    # Some cells of this grid fail, some are solved: both kinds are compared.
    assert 0 < sum(r["converged"] == "false" for r in rows) < len(rows)
    for k, row in enumerate(rows):
        for name, text in row.items():
            mine = flat[name][k]
            if name in ("converged", "stroke_ok"):
                assert mine == (text == "true"), (k, name)
            elif name == "iterations":
                assert mine == (int(text) if text else -1), (k, name)
            elif name == "warning":
                assert mine == text, (k, name)
            elif text == "":
                assert math.isnan(mine), (k, name)
            else:
                assert mine == float(text), (k, name, mine, text)
    # Why the cells failed: the sidecar's reasons, in grid order.
    failed = [(f["h_d"], f["v_d"], f["reason"]) for f in sidecar["summary"]["failed"]]
    mine = [(flat["h_d"][k], flat["v_d"][k], flat["reason"][k])
            for k in range(len(rows)) if not flat["converged"][k]]
    assert mine == failed
    assert all(r == "" for r, c in zip(flat["reason"], flat["converged"]) if c)


def test_table_shapes_and_dtypes():
    t = slipsearch.table(HEIGHTS, VELS)
    dtypes = {"converged": np.bool_, "stroke_ok": np.bool_, "iterations": np.int64,
              "warning": np.object_, "reason": np.object_}
    names = ["h_d", "v_d", "converged", "z_star", "u_star", "A", "B", "K", "Bz",
             "height_error", "residual", "max_compression", "stroke_ok", "iterations",
             "t_stance", "warning", "reason"]
    assert list(t) == names
    for name, a in t.items():
        assert isinstance(a, np.ndarray)
        assert a.shape == (len(HEIGHTS), len(VELS)), name
        assert a.dtype == dtypes.get(name, np.float64), name
    # Rows are heights, columns velocities.
    assert (t["h_d"] == np.array(HEIGHTS)[:, None]).all()
    assert (t["v_d"] == np.array(VELS)[None, :]).all()


def test_table_range_text_equals_the_list():
    a = slipsearch.table("1.0:1.1:0.05", "0:0.5:0.25")
    b = slipsearch.table([1.0, 1.05, 1.1], np.array([0.0, 0.25, 0.5]))
    for name in a:
        assert np.array_equal(a[name], b[name], equal_nan=a[name].dtype == np.float64), name


def test_threads_give_identical_tables():
    one = slipsearch.table(HEIGHTS + [1.3, 1.5], VELS, threads=1)
    two = slipsearch.table(HEIGHTS + [1.3, 1.5], VELS, threads=2)
    five = slipsearch.table(HEIGHTS + [1.3, 1.5], VELS, threads=5)
    for name in one:
        nan = one[name].dtype == np.float64
        assert np.array_equal(one[name], two[name], equal_nan=nan), name
        assert np.array_equal(one[name], five[name], equal_nan=nan), name


def test_table_frame_rows_are_the_csv_rows(cli_table):
    pd = pytest.importorskip("pandas")
    rows, _, _ = cli_table
    frame = slipsearch.table_frame(HEIGHTS, VELS)
    assert isinstance(frame, pd.DataFrame)
    assert list(frame["h_d"]) == [float(r["h_d"]) for r in rows]
    assert list(frame["v_d"]) == [float(r["v_d"]) for r in rows]


def test_gain_table_lookup_interpolates_the_cli_table(cli_table):
    _, _, path = cli_table
    g = slipsearch.GainTable.load(path)
    t = slipsearch.table(HEIGHTS, VELS)
    # At a node: the cell's values.
    at = g.lookup(1.1, 0.0)
    assert (at["u_star"], at["K"], at["A"], at["B"]) == (
        t["u_star"][1, 1], t["K"][1, 1], t["A"][1, 1], t["B"][1, 1]
    )
    assert not at["clamped"]
    # Midway between two solved nodes of a row: their mean (bilinear).
    mid = g.lookup(1.1, -0.75)
    for key in ("u_star", "K", "A", "B"):
        mean = (t[key][1, 0] + t[key][1, 1]) / 2
        assert mid[key] == pytest.approx(mean, rel=1e-12, abs=1e-15), key
    arrays = g.arrays()
    assert list(arrays["heights"]) == HEIGHTS and list(arrays["vels"]) == VELS
    assert np.array_equal(arrays["converged"], t["converged"])
    solved = t["converged"]
    assert np.array_equal(arrays["K"][solved], t["K"][solved])
    # Above the grid the look-up is clamped to its last height.
    high = g.lookup(5.0, 0.0)
    assert high["clamped_h"] and high["h"] == 1.1 and high["K"] == at["K"]


def test_sim_equals_the_cli_json_and_csv(cli, tmp_path):
    out = tmp_path / "run.csv"
    theirs = json.loads(cli("sim", "--height", 1.1, "--vel", 0.5, "--push", "10N@2s+0.1s",
                            "--duration", 4, "--json", "--out", out).stdout)
    mine = slipsearch.sim(1.1, 0.5, duration=4, push=(10, 2, 0.1))
    trajectory = mine.pop("trajectory")
    assert mine == theirs
    with open(out, newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(trajectory["t"]) == len(rows) > 700
    for name, values in trajectory.items():
        if name in ("phase", "controller_phase"):
            assert list(values) == [r[name] for r in rows], name
        else:
            assert values.dtype == np.float64
            assert list(values) == [float(r[name]) for r in rows], name


def test_sim_with_a_table_and_a_step_equals_the_cli(cli, cli_table):
    _, _, path = cli_table
    theirs = json.loads(cli("sim", "--height", 1.1, "--vel", 0.0, "--table", path,
                            "--step", "0.02m@0.3m", "--duration", 3, "--json").stdout)
    mine = slipsearch.sim(1.1, 0.0, table=slipsearch.GainTable.load(path),
                          step="0.02m@0.3m", duration=3)
    mine.pop("trajectory")
    assert mine == theirs
    assert mine["gains"] == str(path) and mine["gains_plant"] == "slip"


def test_sim_lag_model_equals_the_cli(cli):
    """`lag_model` is `--lag-model`; by default the controller models the
    plant's lag, and without noise tracks the target closer than without
    the model (which leaves the lag's steady offset)."""
    path = pathlib.Path(__file__).resolve().parents[2] / "data" / "gains_pogox.csv"
    runs = {}
    for model in (None, 0.0):
        flags = [] if model is None else ["--lag-model", model]
        theirs = json.loads(cli("sim", "--height", 1.1, "--vel", 0.5, "--table", path,
                                "--lag", 0.02, "--duration", 6, "--json", *flags).stdout)
        mine = slipsearch.sim(1.1, 0.5, table=str(path), lag=0.02, lag_model=model, duration=6)
        mine.pop("trajectory")
        assert mine == theirs
        runs[model] = mine["estimate_errors"]["tracking_vx"]["rms"]
    assert runs[None] < 0.005 < runs[0.0]


def test_continue_branch_equals_the_cli_json(cli_json):
    mine = slipsearch.continue_branch("k", 4848.5, 3500, height=1.1, vel=0.5, d=14)
    theirs = cli_json("continue", "--param", "k", "--from", 4848.5, "--to", 3500,
                      "--height", 1.1, "--vel", 0.5, "--set", "d=14")
    assert mine == theirs
    assert mine["points"][0]["param"] == 4848.5 and mine["events"][-1]["kind"] == "end"


def test_continue_branch_of_the_canonical_slip_equals_the_cli_json(cli_json):
    mine = slipsearch.continue_branch("attack_deg", 69, 66, model="seyfarth2003",
                                      jacobian="fd", rtol=1e-11)
    theirs = cli_json("continue", "--model", "seyfarth2003", "--param", "attack_deg",
                      "--from", 69, "--to", 66, "--jacobian", "fd", "--set", "rtol=1e-11")
    assert mine == theirs
    kinds = [e["kind"] for e in mine["events"]]
    # Seyfarth, Geyer & Herr (J Exp Biol 206:2547, 2003, Fig. 6) at 5 m/s
    # from 1 m: the fixed point is stable between the saddle-node at about
    # 66.31° and the period doubling at about 68.85° (docs/model.md §13).
    assert "period_doubling" in kinds and "saddle_node" in kinds
    pd = next(e for e in mine["events"] if e["kind"] == "period_doubling")
    sn = next(e for e in mine["events"] if e["kind"] == "saddle_node")
    assert 68.80 < pd["param"] < 68.90 and 66.26 < sn["param"] < 66.36


def test_params_round_trip_exactly(tmp_path):
    import pickle

    p = slipsearch.Params(k=6000.123456789, theta_n="2deg", bezier=np.array([0, 0.3, 1]),
                          swing="hold", rtol=3e-11)
    assert slipsearch.Params(**p.to_dict()) == p
    path = tmp_path / "p.toml"
    path.write_text(p.to_toml())
    assert slipsearch.Params.from_toml(path) == p
    assert pickle.loads(pickle.dumps(p)) == p
    assert p.replace(k=4848.5, theta_n=0, bezier=[0, 0, 1, 1], swing="bezier",
                     rtol=1e-10) == slipsearch.Params()
    assert p["theta_n"] == pytest.approx(math.radians(2), rel=1e-15)
    assert list(p.to_dict()) == list(slipsearch.param_keys())


def test_an_orbit_not_converged_is_the_cli_best_iterate(cli):
    done = cli("orbit", "--height", 1.1, "--vel", 8, "--json", check=False)
    assert done.returncode == 1
    with pytest.warns(RuntimeWarning) as caught:
        mine = slipsearch.orbit(1.1, 8)
    assert mine.to_dict() == json.loads(done.stdout)
    assert not mine.converged and mine.A is None
    said = [str(w.message) for w in caught]
    assert any("did not converge" in w for w in said)
    assert any(w.startswith("S2S linearisation failed") for w in said)
