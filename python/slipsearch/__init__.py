"""slipsearch from Python: periodic hopping orbits, step-to-step gains, gain
tables and closed-loop runs of the energy-controlled damped SLIP of PogoX,
computed by the same Rust crate as the ``slipsearch`` command line.

Every value equals the command line's (its ``--json``, its CSV) bit for bit.
Bad input raises ``ValueError`` with the command line's message; a model or
solve that fails on valid input raises :class:`ModelError`. Long calls
release the GIL; ``table`` and ``basin`` run on their own threads and stop
on Ctrl-C.

>>> import slipsearch
>>> o = slipsearch.orbit(1.1, 0.5)
>>> o.converged, round(o.A, 3) > 1
(True, True)
"""

import json as _json
import os as _os
import warnings as _warnings

import numpy as _np

from . import _native
from ._native import ModelError, Params, __version__

__all__ = [
    "ModelError",
    "Params",
    "Orbit",
    "Step",
    "GainTable",
    "orbit",
    "step",
    "table",
    "table_frame",
    "sim",
    "continue_branch",
    "basin",
    "push_limit",
    "viability",
    "param_keys",
]


def param_keys():
    """Every parameter key: ``{key: (unit, description)}``, in the order of
    ``slipsearch params`` (the keys ``Params(**overrides)`` takes)."""
    return _native.param_keys()


def _number(name, x):
    """``x`` as a float, a ``ValueError`` naming ``name`` if it is none."""
    if isinstance(x, bool):
        raise ValueError(f"{name} must be a number, got {x!r}")
    try:
        return float(x)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {x!r}") from None


def _params(params, overrides):
    """The parameters of a call: ``params`` (default: the pogox preset) with
    the keyword overrides, as ``--params`` and ``--set``."""
    if params is None:
        return Params(**overrides)
    if isinstance(params, Params):
        return params.replace(**overrides) if overrides else params
    if isinstance(params, (str, _os.PathLike)):
        return Params.from_toml(params, **overrides)
    if isinstance(params, dict):
        return Params(**{**params, **overrides})
    raise ValueError(
        f"params must be a slipsearch.Params, a path to a TOML file or a dict, got {params!r}"
    )


class _Report:
    """A JSON object of the command line as attributes (its keys) and as a
    dict (:meth:`to_dict`)."""

    __slots__ = ("_data",)

    def __init__(self, data):
        object.__setattr__(self, "_data", data)

    def __getattr__(self, name):
        try:
            return self._data[name]
        except KeyError:
            raise AttributeError(
                f"{type(self).__name__} has no attribute {name!r}; its keys are "
                + ", ".join(self._data)
            ) from None

    def __setattr__(self, name, value):
        raise AttributeError(f"{type(self).__name__} is read-only")

    def __dir__(self):
        return list(self._data) + ["to_dict"]

    def __eq__(self, other):
        return type(other) is type(self) and other._data == self._data

    def to_dict(self):
        """The object as ``--json`` prints it (a fresh copy)."""
        return _json.loads(_json.dumps(self._data))


class Orbit(_Report):
    """A periodic orbit with its step-to-step dynamics: the attributes are the
    keys of ``slipsearch orbit --json`` (``z_star``, ``u_star``, ``A``, ``B``,
    ``K``, ``Bz``, ``J``, ``eigenvalues``, ``t_stance``, ``warnings``, ...)."""

    __slots__ = ()

    def __repr__(self):
        d = self._data
        return (
            f"Orbit(h_d={d['h_d']!r}, v_d={d['v_d']!r}, converged={d['converged']}, "
            f"z_star={d['z_star']!r}, u_star={d['u_star']!r}, A={d['A']!r}, B={d['B']!r}, "
            f"K={d['K']!r})"
        )


class Step(_Report):
    """One step of the apex-to-apex map: the attributes are the keys of
    ``slipsearch map --json`` (``z_next``, ``v_next``, ``t_stance``,
    ``theta_td``, ``max_compression``, ...)."""

    __slots__ = ()

    def __repr__(self):
        d = self._data
        return (
            f"Step(z={d['z']!r}, v={d['v']!r}, u={d['u']!r}, h_d={d['h_d']!r}, "
            f"z_next={d['z_next']!r}, v_next={d['v_next']!r})"
        )


def orbit(height, vel, params=None, *, jacobian="fd", plant="slip", **overrides):
    """The periodic orbit for apex height ``height`` (m) and forward velocity
    ``vel`` (m/s), with its S2S linearisation ``A``, ``B``, deadbeat gain
    ``K`` and ``J``, as ``slipsearch orbit --json``.

    ``params``: a :class:`Params`, a TOML file or a dict (default: pogox);
    ``overrides``: parameter keys, as ``--set`` (``k=6000``). ``jacobian``:
    ``"fd"`` (central differences) or ``"exact"`` (the SLIP only).
    ``plant``: ``"slip"`` or ``"rigid"``. An orbit Newton did not converge
    on comes back with ``converged = False`` (the best iterate); a failed
    linearisation leaves ``A`` ... ``eigenvalues`` ``None``, with a warning.
    """
    p = _params(params, overrides)
    text, lin_error = _native.orbit(
        p, _number("height", height), _number("vel", vel), plant, jacobian
    )
    if lin_error is not None:
        _warnings.warn(f"S2S linearisation failed: {lin_error}", RuntimeWarning, stacklevel=2)
    o = Orbit(_json.loads(text))
    if not o.converged:
        _warnings.warn(
            f"the orbit solve did not converge ({o.stop} after {o.iterations} iterations, "
            f"residual {o.residual:.1e}); the best iterate is returned",
            RuntimeWarning, stacklevel=2,
        )
    return o


def step(z, vel, u, height=None, params=None, *, plant="slip", **overrides):
    """One evaluation of the apex-to-apex map from apex ``(z, vel)`` (m, m/s)
    with touchdown angle ``u`` (rad, or a string like ``"2deg"``) towards the
    desired apex height ``height`` (default ``z``), with its report, as
    ``slipsearch map --json``."""
    p = _params(params, overrides)
    h = None if height is None else _number("height", height)
    if not isinstance(u, str):
        u = _number("u", u)
    text = _native.step(p, _number("z", z), _number("vel", vel), u, h, plant)
    return Step(_json.loads(text))


_COUNTS = ("iterations",)
_FLAGS = ("converged", "stroke_ok")
_WORDS = ("warning", "reason")


def _axis(name, values):
    if isinstance(values, str):
        return values
    try:
        return [_number(name, x) for x in _np.asarray(values, dtype=object).ravel()]
    except TypeError:
        raise ValueError(f"{name} must be a list of numbers or a range \"START:STOP:STEP\"") from None



def _grid_arrays(columns, shape, flags, counts, words):
    """The columns of a grid's rows as numpy arrays of ``shape``: booleans
    for ``flags``, int64 for ``counts``, objects for ``words``, float64 for
    the rest."""
    out = {}
    for name, values in columns.items():
        if name in flags:
            dtype = bool
        elif name in counts:
            dtype = _np.int64
        elif name in words:
            dtype = object
        else:
            dtype = _np.float64
        out[name] = _np.array(values, dtype=dtype).reshape(shape)
    return out

def table(heights, vels, params=None, *, threads=None, jacobian="fd", plant="slip",
          force=False, **overrides):
    """A gain table over ``heights`` x ``vels`` (lists of increasing numbers,
    or ranges ``"START:STOP:STEP"`` as ``--heights``/``--vels`` read them),
    as ``slipsearch table`` solves it: a dict of numpy arrays shaped
    ``(len(heights), len(vels))``, one per column of the table's CSV
    (``h_d``, ``v_d``, ``converged``, ``z_star``, ``u_star``, ``A``, ``B``,
    ``K``, ``Bz``, ``height_error``, ``residual``, ``max_compression``,
    ``stroke_ok``, ``iterations``, ``t_stance``, ``warning``), and ``reason``
    (why a cell failed; ``""`` for a solved one).

    A failed cell has ``converged = False``, NaN numbers, ``stroke_ok =
    False`` and ``iterations = -1``. Rows are solved on ``threads`` threads
    (default: every core) with the GIL released; the result does not depend
    on the count. Ctrl-C stops the run (``KeyboardInterrupt``).
    """
    p = _params(params, overrides)
    threads = _threads(threads)
    columns, nh, nv = _native.table(
        p, _axis("heights", heights), _axis("vels", vels), plant, jacobian, threads,
        bool(force),
    )
    return _grid_arrays(columns, (nh, nv), _FLAGS, _COUNTS, _WORDS)


def table_frame(heights, vels, params=None, **kwargs):
    """:func:`table` as a pandas DataFrame, one row per cell in the CSV's
    order (heights outer, velocities inner). Needs pandas."""
    try:
        import pandas as pd
    except ImportError:
        raise ImportError("table_frame needs pandas: pip install pandas") from None
    t = table(heights, vels, params, **kwargs)
    return pd.DataFrame({name: a.ravel() for name, a in t.items()})


class GainTable:
    """A gain table read from a CSV of ``slipsearch table``, validated as the
    command line reads it, with the controller's bilinear look-up."""

    __slots__ = ("_t",)

    def __init__(self, native):
        self._t = native

    @classmethod
    def load(cls, path):
        """Reads and checks the table at ``path``."""
        return cls(_native._GainTable.load(_os.fspath(path)))

    @property
    def path(self):
        """The file it was read from."""
        return self._t.path

    def lookup(self, h, v):
        """``{u_star, K, A, B, h, v, clamped, clamped_h, clamped_v}`` at apex
        height ``h`` (m) and velocity ``v`` (m/s), interpolated bilinearly and
        clamped to the grid, as the controller looks gains up."""
        return self._t.lookup(_number("h", h), _number("v", v))

    def arrays(self):
        """``heights``, ``vels`` and ``converged``, ``u_star``, ``K``, ``A``,
        ``B`` as numpy arrays shaped ``(len(heights), len(vels))``."""
        hs, vs, cols = self._t.arrays()
        shape = (len(hs), len(vs))
        out = {"heights": _np.array(hs), "vels": _np.array(vs)}
        for name, values in cols.items():
            dtype = bool if name == "converged" else _np.float64
            out[name] = _np.array(values, dtype=dtype).reshape(shape)
        return out

    def __repr__(self):
        return f"GainTable.load({str(self.path)!r})"


def _texts(name, value, spell):
    """A list of the command line's spellings: ``None``, one spelling, a
    tuple of numbers (spelt by ``spell``) or a list of either."""
    if value is None:
        return []
    if isinstance(value, str) or (isinstance(value, tuple) and not any(
            isinstance(v, (tuple, list, str)) for v in value)):
        value = [value]
    out = []
    for v in value:
        if isinstance(v, str):
            out.append(v)
        elif isinstance(v, tuple):
            try:
                out.append(spell(*[repr(_number(name, x)) for x in v]))
            except TypeError:
                raise ValueError(f"{name} {v!r} has the wrong number of values") from None
        else:
            raise ValueError(f"{name} must be a string, a tuple of numbers or a list of them, got {v!r}")
    return out


_TRAJECTORY_WORDS = ("phase", "controller_phase")


def sim(height, vel=0.0, params=None, *, duration=10.0, push=None, push_y=None, step=None,
        retarget=None, plant="slip", table=None, gains=None, vel_y=0.0, dim=2, lag=0.0,
        lag_model=None, noise=None, seed=1, rate=200.0, u_max=0.35, bias_correction=False, estimator="arc",
        **overrides):
    """The embedded controller in closed loop, as ``slipsearch sim``: the
    summary of ``--json`` as a dict, with the trajectory of ``--out`` under
    ``"trajectory"`` (a dict of numpy arrays, one per tick).

    ``push``: ``"10N@3s+0.1s"``, a tuple ``(force, start, duration)`` or a
    list of them; ``push_y`` the same, laterally (``dim=3``). ``step``:
    ``"0.12m@2m"`` or ``(rise, position)``; ``retarget``: ``"1@5s"`` or
    ``(vx, t)`` / ``(vx, vy, t)``; ``noise``: ``"0.005"``, ``"0.005,0.05"``
    or ``(pos_sigma, vel_sigma)``. ``table``: a CSV path or a
    :class:`GainTable` (default: the needed orbits solved on the spot, on
    the map ``gains`` names: ``"plant"`` or ``"slip"``). ``estimator``:
    ``"arc"`` (the flight-arc fit, default) or ``"none"`` (each tick's
    measurement, the paper's controller). ``lag_model``: the attitude lag
    (s) the controller is told and models, as ``--lag-model`` (default
    ``None``: ``lag`` on the SLIP plant with ``estimator="arc"``, 0 with
    ``"none"`` and on the rigid plant). A robot that falls
    is a result (``fell = True``), not an error.
    """
    p = _params(params, overrides)
    if isinstance(table, GainTable):
        table = str(table.path)
    elif table is not None:
        table = _os.fspath(table)
    if noise is not None and not isinstance(noise, str):
        noise = ",".join(repr(_number("noise", x)) for x in (noise if isinstance(noise, (tuple, list)) else [noise]))
    if isinstance(dim, bool) or not isinstance(dim, (int, _np.integer)) or dim not in (2, 3):
        raise ValueError(f"dim must be 2 (planar) or 3 (3-D), got {dim!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, _np.integer)) or not 0 <= seed < 2**64:
        raise ValueError(f"seed must be a whole number from 0 to 2**64 - 1, got {seed!r}")
    request = {
        "height": _number("height", height),
        "vel": _number("vel", vel),
        "vel_y": _number("vel_y", vel_y),
        "dim": int(dim),
        "plant": plant,
        "duration": _number("duration", duration),
        "push": _texts("push", push, lambda f, t, d: f"{f}N@{t}s+{d}s"),
        "push_y": _texts("push_y", push_y, lambda f, t, d: f"{f}N@{t}s+{d}s"),
        "step": _texts("step", step, lambda r, x: f"{r}m@{x}m"),
        "retarget": _texts("retarget", retarget, lambda *v: ",".join(v[:-1]) + f"@{v[-1]}s"),
        "lag": _number("lag", lag),
        "lag_model": None if lag_model is None else _number("lag_model", lag_model),
        "noise": noise,
        "seed": int(seed),
        "rate": _number("rate", rate),
        "u_max": u_max if isinstance(u_max, str) else _number("u_max", u_max),
        "bias_correction": bool(bias_correction),
        "estimator": estimator,
        "table": table,
        "gains": gains,
    }
    if not isinstance(plant, str) or (gains is not None and not isinstance(gains, str)):
        raise ValueError("plant and gains are names: \"slip\", \"rigid\", \"plant\"")
    if not isinstance(estimator, str):
        raise ValueError(f"estimator is a name: \"arc\" or \"none\", got {estimator!r}")
    text, trajectory, warnings = _native.sim(p, request)
    for w in warnings:
        _warnings.warn(w, RuntimeWarning, stacklevel=2)
    out = _json.loads(text)
    out["trajectory"] = {
        name: _np.array(values, dtype=object if name in _TRAJECTORY_WORDS else _np.float64)
        for name, values in trajectory.items()
    }
    return out



_TOLERANCES = ("rtol", "atol")


def continue_branch(param, start, end, params=None, *, height=None, vel=None, model="slip",
                    jacobian="exact", ds=None, ds_max=None, max_points=None,
                    stop_at_fold=False, **overrides):
    """The periodic orbit followed as the parameter ``param`` moves from
    ``start`` to ``end`` (pseudo-arclength continuation), as ``slipsearch
    continue --param P --from START --to END --json``: a dict with the
    ``points`` (each ``param``, ``z_star``, ``u_star``, multipliers, ...), the
    ``events`` (folds, saddle-nodes, period doublings, the stroke limit,
    thrust saturation, ...) and why it ended (``stop``, ``stop_text``).

    ``param``: a real-valued parameter key (``k``, ``d``, ``f_max``, ...),
    ``h_d`` or ``v_d``; ``attack_deg`` with ``model="seyfarth2003"`` (the
    canonical SLIP of Seyfarth et al. 2003, which takes only the overrides
    ``rtol`` and ``atol``). ``height``, ``vel``: the orbit's request (the
    branch's own value for ``h_d``/``v_d``). A branch that stops early
    (Newton failed with the smallest step) is returned with a warning.
    """
    canonical = model == "seyfarth2003"
    if canonical:
        other = params is not None or any(k not in _TOLERANCES for k in overrides)
        p = Params(**{k: v for k, v in overrides.items() if k in _TOLERANCES})
    else:
        other = False
        p = _params(params, overrides)
    count = None
    if max_points is not None:
        if isinstance(max_points, bool) or not isinstance(max_points, (int, _np.integer)) \
                or max_points < 0:
            raise ValueError(f"max_points must be a whole number, at least 2, got {max_points!r}")
        count = int(max_points)
    request = {
        "param": str(param),
        "from": _number("start", start),
        "to": _number("end", end),
        "height": None if height is None else _number("height", height),
        "vel": None if vel is None else _number("vel", vel),
        "model": str(model),
        "jacobian": str(jacobian),
        "ds": None if ds is None else _number("ds", ds),
        "ds_max": None if ds_max is None else _number("ds_max", ds_max),
        "max_points": count,
        "stop_at_fold": bool(stop_at_fold),
        "other_params": other,
    }
    text, completed, stop = _native.branch(p, request)
    if not completed:
        _warnings.warn(f"the branch stopped early: {stop}", RuntimeWarning, stacklevel=2)
    return _json.loads(text)


def _threads(threads):
    """``threads`` checked as ``--threads`` (``None``: every core)."""
    if threads is None:
        return None
    if isinstance(threads, bool) or not isinstance(threads, (int, _np.integer)):
        raise ValueError(f"threads must be a whole number from 1 to 1024, got {threads!r}")
    if not 1 <= threads <= 1024:
        raise ValueError(f"threads must be from 1 to 1024, got {threads}")
    return int(threads)


def _loop(height, vel, plant, table, gains, rate, u_max, threads):
    """The closed loop's options ``basin`` and ``push-limit`` share."""
    if isinstance(table, GainTable):
        table = str(table.path)
    elif table is not None:
        table = _os.fspath(table)
    if not isinstance(plant, str) or (gains is not None and not isinstance(gains, str)):
        raise ValueError("plant and gains are names: \"slip\", \"rigid\", \"plant\"")
    return {
        "height": _number("height", height),
        "vel": _number("vel", vel),
        "plant": plant,
        "table": table,
        "gains": gains,
        "rate": _number("rate", rate),
        "u_max": u_max if isinstance(u_max, str) else _number("u_max", u_max),
        "threads": _threads(threads),
    }


def _warn_all(warnings):
    for w in warnings:
        _warnings.warn(w, RuntimeWarning, stacklevel=3)


_BASIN_FLAGS = ("recovered",)
_BASIN_COUNTS = ("hops", "apexes")
_BASIN_WORDS = ("reason",)


def basin(height, vel, z, vx, *, plant="slip", table=None, gains=None, hops=2, rate=200.0,
          u_max=0.35, threads=None, params=None, **overrides):
    """The basin of the closed loop towards apex height ``height`` (m) and
    velocity ``vel`` (m/s) over the start apexes ``z`` x ``vx`` (lists of
    increasing numbers or ranges ``"START:STOP:STEP"``, as ``--z``/``--vx``),
    as ``slipsearch basin`` computes it: a dict of numpy arrays shaped
    ``(len(z), len(vx))``, one per column of its CSV (``z0``, ``vx0``,
    ``recovered``, ``hops``, ``reason``, ``apexes``, ``z_last``,
    ``vx_last``, ``max_compression``, ``t_end``).

    ``hops`` is -1 where the CSV leaves it empty, ``reason`` ``""`` for a
    recovered cell. ``hops`` (the argument): most hops a recovered cell may
    take. ``table``: a CSV path or a :class:`GainTable` (default: the
    target's orbits solved on the spot on the map ``gains`` names,
    ``"plant"`` or ``"slip"``). Rows run on ``threads`` threads (default:
    every core) with the GIL released; the result does not depend on the
    count. Ctrl-C stops the run (``KeyboardInterrupt``).
    """
    p = _params(params, overrides)
    if isinstance(hops, bool) or not isinstance(hops, (int, _np.integer)) or hops < 0:
        raise ValueError(f"hops must be a whole number, at most 1000, got {hops!r}")
    request = _loop(height, vel, plant, table, gains, rate, u_max, threads)
    columns, nz, nv, warnings = _native.basin(p, request, _axis("z", z), _axis("vx", vx),
                                              int(hops))
    _warn_all(warnings)
    return _grid_arrays(columns, (nz, nv), _BASIN_FLAGS, _BASIN_COUNTS, _BASIN_WORDS)


def push_limit(height, vel, phases, *, push_duration=0.1, direction="forward", plant="slip",
               table=None, gains=None, rate=200.0, u_max=0.35, threads=None, params=None,
               **overrides):
    """The largest push (N) of ``push_duration`` (s) along ``direction``
    (``"forward"``, ``"backward"``, ``"sideways"``: the 3-D model) the closed
    loop towards ``(height, vel)`` recovers from, at each of ``phases``
    (fractions of the steady hop's period after an apex, in [0, 1): a list
    or ``"START:STOP:STEP"``), as ``slipsearch push-limit --json``: a dict
    with the ``steady`` hop and one of ``points`` per phase (``phase``,
    ``t``, ``max_force``, ``min_failing``, ``reason``). The other options
    as :func:`basin`'s; phases run on ``threads`` threads, the result
    independent of the count."""
    p = _params(params, overrides)
    if not isinstance(direction, str):
        raise ValueError(f"direction must be \"forward\", \"backward\" or \"sideways\", got {direction!r}")
    request = _loop(height, vel, plant, table, gains, rate, u_max, threads)
    text, warnings = _native.push_limit(p, request, _axis("phases", phases),
                                        _number("push_duration", push_duration), direction)
    _warn_all(warnings)
    return _json.loads(text)


def viability(height, z, vx, *, angles=None, u_max=0.35, threads=None, params=None, **overrides):
    """The viability kernel of the open-loop SLIP map (the energy controller
    towards ``height`` in flight, the touchdown angle as the input) on the
    apex states ``z`` x ``vx`` and the touchdown ``angles`` (rad; default 41
    evenly spaced from ``-u_max`` to ``u_max``), as ``slipsearch viability
    --json``: its dict (``h_d``, ``u_max``, ``states``, ``angles``,
    ``viable``, ``fraction``, ``iterations``, ``seconds``) with the kernel
    under ``"kernel"``, a numpy bool array shaped ``(len(z), len(vx))`` (the
    ``viable`` column of ``--out``). The result does not depend on
    ``threads``."""
    p = _params(params, overrides)
    if angles is not None:
        angles = _axis("angles", angles)
    if not isinstance(u_max, str):
        u_max = _number("u_max", u_max)
    text, viable, nz, nv = _native.viability(
        p, _number("height", height), _axis("z", z), _axis("vx", vx), angles, u_max,
        _threads(threads),
    )
    out = _json.loads(text)
    out["kernel"] = _np.array(viable, dtype=bool).reshape(nz, nv)
    return out
