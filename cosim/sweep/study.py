"""Study files: a grid of closed-loop runs described by data (format in ``docs/studies.md``).

A study file (``cosim/studies/<name>.json``) names a scenario, the modes, fixed run parameters
and grid axes; :func:`load_study` validates it into a :class:`Study`. Every grid point gets a
seed derived from the study's seed and the point's parameters (:func:`point_seed`), so a
point's result depends neither on the order, the worker count nor the machine that ran it.
"""

import copy
import itertools
import json
import math
import re
import zlib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ...controller.kalman import OPTION_NAMES, KalmanOptions
from ...physics.checks import check_choice
from ...physics.datafiles import read_json
from ..run import check_schemes, result_modes
from ..scenarios import DEFAULT_PROFILE, data_file, load_scenario, shipped_names

STUDY_DIR = Path(__file__).parents[1] / "studies"
PLOT_KINDS = ("lines", "series", "surface", "bars")
REDUCTIONS = ("mean", "max", "min", "peak")
# Largest grid run without asking (docs/studies.md): a bigger one is most likely a typo in a
# count, and would run for hours before anyone noticed.
MAX_POINTS = 10_000
# Values of one axis resolved when a study is loaded (each costs a scenario load, ~0.3 ms); a
# longer axis is sampled evenly, and a bad value between the samples fails when its point runs.
CHECKED_PER_AXIS = 1000
# A study's name becomes a file and folder name: letters, digits, '.', '_', '-', starting with
# a letter or digit (so never '..', a hidden file, an absolute path or a sub-folder).
SAFE_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]{0,99}")
# Top-level keys: the JSON type each must have.
_STUDY_KEYS = {"name": str, "description": str, "figure": str, "scenario": str, "modes": list,
               "parameters": dict, "axes": dict, "trajectory": dict, "seed": int,
               "common_seed": list, "series": (dict, type(None)), "plot": dict, "quick": dict,
               "paper": list, "crossings": list, "notes": str}
_QUICK_KEYS = {"parameters": dict, "axes": dict, "series": (dict, type(None))}
_TYPE_NAMES = {str: "a string", list: "a list", dict: "an object", int: "an integer"}


def available_studies():
    """Names of the shipped studies, sorted."""
    return shipped_names(STUDY_DIR)


def _clean(value):
    """A float axis value rounded to 12 significant digits (stable keys and file names)."""
    if isinstance(value, float):
        return float(f"{value:.12g}")
    return value


def _is_number(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def axis_length(name, spec):
    """The number of values of one axis, from its spec alone (a count is not expanded, so a
    huge grid is refused before any memory is spent on it)."""
    if isinstance(spec, list):
        if not spec:
            raise ValueError(f"axis {name!r} has no values")
        return len(spec)
    if isinstance(spec, dict) and len(spec) == 1 and next(iter(spec)) in ("linspace", "logspace"):
        kind, args = next(iter(spec.items()))
        if not (isinstance(args, list) and len(args) == 3 and all(map(_is_number, args))
                and all(math.isfinite(a) for a in args) and int(args[2]) == args[2] >= 1):
            raise ValueError(f"axis {name!r}: {kind} needs [start, stop, count] (finite numbers, "
                             f"count an integer >= 1), got {args!r}")
        return int(args[2])
    raise ValueError(f"axis {name!r} must be a list of values or {{\"linspace\" | \"logspace\": "
                     f"[start, stop, count]}}, got {spec!r}")


def axis_values(name, spec):
    """The values of one axis: a list, or {"linspace"|"logspace": [start, stop, n]}; each a
    string, a boolean or a finite number, none repeated."""
    axis_length(name, spec)
    if isinstance(spec, list):
        values = spec
    else:
        kind, (start, stop, count) = next(iter(spec.items()))
        values = getattr(np, kind)(float(start), float(stop), int(count)).tolist()
    values = [_clean(v) for v in values]
    seen = set()
    for value in values:
        if not (isinstance(value, (str, bool)) or _is_number(value)) \
                or (_is_number(value) and not math.isfinite(value)):
            raise ValueError(f"axis {name!r}: values must be strings, booleans or finite numbers, "
                             f"got {value!r}")
        if (type(value), value) in seen:
            raise ValueError(f"axis {name!r} repeats the value {value!r}")
        seen.add((type(value), value))
    return values


def grid_size(axes):
    """Number of grid points of the axes' specs (name -> list or linspace / logspace), without
    expanding them."""
    return math.prod(axis_length(name, spec) for name, spec in axes.items())


@dataclass
class Study:
    """A resolved study file.

    Attributes
    ----------
    name, description, figure : str
    scenario : str
        Default scenario (an axis or parameter ``scenario`` overrides it).
    modes : list of str
        Schemes compared ('ideal' is added).
    parameters : dict
        Fixed parameters of every point.
    axes : dict name -> list
        Grid axes, in order (the grid is their Cartesian product, the last varying fastest).
    trajectory : dict
        Trajectory overrides; a string "$name" is replaced by the point's parameter ``name``.
    seed : int
        Study seed.
    common_seed : list of str
        Parameters left out of the seed: points that differ only in them share realisations.
    series : dict or None
        ``{"every": s}``: also keep the loss over time, averaged in bins of ``every`` s.
    plot : dict
        How to draw the figure (see ``docs/studies.md``).
    paper : list of dict
        The paper's values to compare with (used by
        :mod:`~ris_predictive_control.cosim.results_report`).
    crossings : list of dict
        ``{"mode", "other", "paper"}``: the report gives the x of a ``lines`` plot where
        ``mode`` starts to lose more than ``other`` (and the paper's statement of it).
    notes : str
    path : Path
    data : dict
        The file's content after the quick overrides (what workers receive).
    """

    name: str
    description: str
    figure: str
    scenario: str
    modes: list
    parameters: dict
    axes: dict
    trajectory: dict
    seed: int
    common_seed: list
    series: dict
    plot: dict
    paper: list
    notes: str
    path: Path
    crossings: list = field(default_factory=list)
    data: dict = field(repr=False, default_factory=dict)
    quick: bool = False

    @property
    def reported_modes(self):
        """The modes its records hold losses of: :attr:`modes`, then the ideal beam with the
        quantised phases (``ideal-q``) in a study that sets ``bits``."""
        return result_modes(self.modes, "bits" in self.axes
                            or self.parameters.get("bits") is not None)

    @property
    def size(self):
        """Number of grid points (the product of the axis lengths)."""
        return math.prod(len(values) for values in self.axes.values())

    def point_seed(self, params):
        """Run seed of a point (see :func:`point_seed`)."""
        return point_seed(self.seed, {k: v for k, v in params.items() if k not in self.common_seed})

    def iter_points(self):
        """Every grid point's parameters (fixed + axes), in grid order, one at a time."""
        names = list(self.axes)
        for combo in itertools.product(*(self.axes[n] for n in names)):
            yield {**self.parameters, **dict(zip(names, combo))}

    def points(self):
        """Every grid point's parameters (fixed + axes), in grid order, as a list."""
        return list(self.iter_points())

    def corner(self, index, **changes):
        """The point with every axis at its value ``index`` (0: first, -1: last), then
        ``changes``; the grid is never expanded."""
        return {**self.parameters, **{n: v[index] for n, v in self.axes.items()}, **changes}


def _non_finite(value, where=""):
    """Dotted paths of the NaN / Infinity numbers in ``value`` (Python's JSON reader accepts
    them, JSON does not)."""
    if isinstance(value, float) and not math.isfinite(value):
        yield where
    elif isinstance(value, dict):
        for key, item in value.items():
            yield from _non_finite(item, f"{where}.{key}" if where else str(key))
    elif isinstance(value, list):
        for i, item in enumerate(value):
            yield from _non_finite(item, f"{where}[{i}]")


def _check_types(data, keys, where, prefix=""):
    unknown = sorted(prefix + k for k in set(data) - set(keys))
    if unknown:
        raise ValueError(f"{where}: unknown key(s) {', '.join(unknown)}; expected "
                         f"{', '.join(sorted(prefix + k for k in keys))}")
    for key, kind in keys.items():
        if key in data and (not isinstance(data[key], kind) or isinstance(data[key], bool)):
            expected = _TYPE_NAMES.get(kind, "an object or null")
            raise ValueError(f"{where}: {prefix}{key} must be {expected}, got {data[key]!r}")


def check_study_name(name, where="study"):
    """``name`` if it is a plain file name (:data:`SAFE_NAME`), else a ValueError: the name
    becomes the default output folder and the figure's file name."""
    if not (isinstance(name, str) and SAFE_NAME.fullmatch(name)):
        raise ValueError(f"{where}: name must be a plain file name (letters, digits, '.', '_', "
                         f"'-', starting with a letter or digit, at most 100), got {name!r}")
    return name


def _check_plot(plot, axes, parameters, where):
    """The plot's coordinates are numeric axes or parameters, so drawing never fails after
    the sweep has run."""
    coordinates = {"lines": ["x"], "surface": ["x", "y"], "series": [], "bars": ["x"]}[plot["kind"]]
    panels = plot.get("panels", [])
    if not (isinstance(panels, list) and all(isinstance(p, str) for p in panels)):
        raise ValueError(f"{where}: plot panels must be a list of axis names, got {panels!r}")
    for key in coordinates:
        name = plot.get(key)
        values = axes.get(name, [parameters[name]] if name in parameters else None)
        if not (isinstance(name, str) and values is not None):
            raise ValueError(f"{where}: plot {key} must name an axis or a parameter (axes: "
                             f"{', '.join(axes)}), got {name!r}")
        categorical = plot["kind"] == "bars" or (key == "x" and plot.get("xcategorical"))
        if not categorical and not all(_is_number(v) for v in values):
            raise ValueError(f"{where}: plot {key} {name!r} must have numeric values (or the "
                             "plot \"xcategorical\": true)")
    for key in ("xscale", "yscale"):
        if key in plot:
            check_choice(f"plot {key} in {where}", plot[key], ("linear", "log"))
    if not isinstance(plot.get("modes", []), list) or not isinstance(plot.get("shade", {}), dict):
        raise ValueError(f"{where}: plot modes must be a list and plot shade an object")


def _check_paper(paper, where):
    for i, check in enumerate(paper):
        at = f"{where}: paper[{i}]"
        if not (isinstance(check, dict) and isinstance(check.get("label"), str)):
            raise ValueError(f"{at} must be an object with a 'label' string, got {check!r}")
        if not isinstance(check.get("where", {}), dict) \
                or not isinstance(check.get("paper", {}), dict):
            raise ValueError(f"{at}: 'where' and 'paper' must be objects")
        check_choice(f"reduction in {at}", check.get("reduce", "mean"), REDUCTIONS)
        if not isinstance(check.get("window", ""), str):
            raise ValueError(f"{at}: 'window' must be a string")


def _check_crossings(crossings, modes, plot, where):
    for i, c in enumerate(crossings):
        at = f"{where}: crossings[{i}]"
        if not (isinstance(c, dict) and c.get("mode") in modes and c.get("other") in modes
                and isinstance(c.get("paper", ""), str) and set(c) <= {"mode", "other", "paper"}):
            raise ValueError(f"{at} must be {{\"mode\", \"other\", \"paper\"}} with two of the "
                             f"study's modes, got {c!r}")
        if plot["kind"] != "lines":
            raise ValueError(f"{at}: crossings need a 'lines' plot (an x axis)")


def _sample(values, most=CHECKED_PER_AXIS):
    """``values`` if there are at most ``most``, else ``most`` of them evenly spread (the last
    included)."""
    if len(values) <= most:
        return values
    return [values[i] for i in np.linspace(0, len(values) - 1, most).round().astype(int)]


def _check_points(study, where):
    """Resolve the first point, each axis value once and the last point, so a bad value fails
    here, naming its axis, and not in a worker after hours (the grid is never expanded)."""
    def resolve(point, what=""):
        try:
            resolve_point(study, point)
        except (ValueError, TypeError) as exc:
            raise ValueError(f"{where}: {what}{exc}") from None

    resolve(study.corner(0))
    for name, values in study.axes.items():
        for value in _sample(values)[1:]:
            resolve(study.corner(0, **{name: value}), f"axes.{name} = {value!r}: ")
    resolve(study.corner(-1))


def _grid_axes(specs, max_points, where):
    """The axes' values, after refusing a grid larger than ``max_points`` from the specs."""
    try:
        size = grid_size(specs)
        if max_points is not None and size > max_points:
            shape = " x ".join(f"{axis_length(n, s)} {n}" for n, s in specs.items())
            raise ValueError(f"the grid has {size:,} points ({shape}), more than the limit of "
                             f"{max_points:,}; pass --max-points {size} to run it anyway")
        return {name: axis_values(name, spec) for name, spec in specs.items()}
    except ValueError as exc:
        raise ValueError(f"{where}: {exc}") from None


def _apply_quick(data, where):
    q = data.pop("quick", None) or {}
    _check_types(q, _QUICK_KEYS, where, "quick.")
    return q


def study_from_data(data, path=None, quick=False, max_points=MAX_POINTS, check_points=True):
    """Build and validate a :class:`Study` from a study file's dictionary.

    ``max_points``: refuse a grid of more points (None: no limit). ``check_points``: resolve
    sample points (each axis value once); workers, which get an already checked study, skip it.
    """
    data = copy.deepcopy(data)
    where = f"study file {path}" if path else "study"
    if not isinstance(data, dict):
        raise ValueError(f"{where} must hold a JSON object")
    bad = next(_non_finite(data), None)
    if bad is not None:
        raise ValueError(f"{where}: {bad} is NaN or infinite; values must be finite numbers")
    _check_types(data, _STUDY_KEYS, where)
    for key in ("name", "scenario", "modes", "axes"):
        if key not in data:
            raise ValueError(f"{where} lacks the key {key!r}")
    check_study_name(data["name"], where)
    q = _apply_quick(data, where)
    if quick and q:
        data["parameters"] = {**data.get("parameters", {}), **q.get("parameters", {})}
        data["axes"] = {**data["axes"], **q.get("axes", {})}
        if "series" in q:
            data["series"] = q["series"]
    modes = [m for m in check_schemes(list(data["modes"])) if m != "ideal"]
    if not modes:
        raise ValueError(f"{where}: modes must name at least one mode besides 'ideal'")
    if not data["axes"]:
        raise ValueError(f"{where}: axes must be a non-empty object name -> values")
    axes = _grid_axes(data["axes"], max_points, where)
    parameters = dict(data.get("parameters", {}))
    if "seed" in parameters or "seed" in axes:
        raise ValueError(f"{where}: the run seed is derived per point from the study's 'seed'; "
                         "do not set it as a parameter")
    seed = data.get("seed", 0)
    if seed < 0:
        raise ValueError(f"{where}: seed must be an integer >= 0, got {seed!r}")
    common = data.get("common_seed", [])
    if not all(isinstance(c, str) for c in common):
        raise ValueError(f"{where}: common_seed must be a list of parameter names, got {common!r}")
    plot = dict(data.get("plot", {}))
    plot.setdefault("kind", "lines")
    check_choice(f"plot kind in {where}", plot["kind"], PLOT_KINDS)
    series = data.get("series")
    every = series.get("every") if isinstance(series, dict) else None
    if series is not None and not (_is_number(every) and every > 0):
        raise ValueError(f"{where}: series must be {{\"every\": seconds > 0}}, got {series!r}")
    _check_paper(data.get("paper", []), where)
    _check_crossings(data.get("crossings", []), modes, plot, where)
    study = Study(name=data["name"], description=data.get("description", ""),
                  figure=data.get("figure", ""), scenario=data["scenario"], modes=modes,
                  parameters=parameters, axes=axes, trajectory=dict(data.get("trajectory", {})),
                  seed=seed, common_seed=common, series=series, plot=plot,
                  paper=list(data.get("paper", [])), notes=data.get("notes", ""),
                  crossings=list(data.get("crossings", [])),
                  path=Path(path) if path else None, data=data, quick=bool(quick and q))
    if check_points:
        _check_points(study, where)
    _check_plot(plot, axes, parameters, where)
    return study


def load_study(name, quick=False, max_points=MAX_POINTS):
    """Load a shipped study (see :func:`available_studies`) or a study file.

    Parameters
    ----------
    name : str
        Study name or path to a ``.json`` study file.
    quick : bool
        Apply the file's ``quick`` overrides (fewer realisations, a smaller grid).
    max_points : int or None
        Refuse a grid of more points than this (default :data:`MAX_POINTS`; None: no limit).
    """
    if not str(name).endswith(".json") and not SAFE_NAME.fullmatch(str(name)):
        raise ValueError(f"unknown study {name!r}; available: {', '.join(available_studies())} "
                         "(or a path to a study .json file)")
    path = data_file(name, STUDY_DIR, "study")
    return study_from_data(read_json(path, "study file"), path, quick, max_points)


# --- one grid point ---------------------------------------------------------------------------

def _substitute(template, params, used):
    if isinstance(template, str) and template.startswith("$"):
        name = template[1:]
        if name not in params:
            raise ValueError(f"{template} is neither a parameter nor an axis")
        used.add(name)
        return params[name]
    if isinstance(template, list):
        return [_substitute(v, params, used) for v in template]
    if isinstance(template, dict):
        return {k: _substitute(v, params, used) for k, v in template.items()}
    return template


def resolve_point(study, params):
    """(scenario name, load_scenario keyword arguments, Kalman options) of one grid point.

    Parameter names: ``scenario``, ``profile``; ``kalman.<option>`` (see
    :class:`~ris_predictive_control.controller.kalman.KalmanOptions`); ``trajectory.<key>``;
    names used as ``$name`` in the study's ``trajectory`` or as a parameter's value (``"M":
    "$ris", "N": "$ris"`` ties two parameters to one axis); everything else is a
    :class:`~ris_predictive_control.cosim.scenarios.RunConfig` field.
    """
    used = set()
    trajectory = _substitute(study.trajectory, params, used)
    params = {key: value if key in ("scenario", "profile") else _substitute(value, params, used)
              for key, value in params.items()}
    kwargs, kalman = {"trajectory": trajectory}, {}
    name = study.scenario
    for key, value in params.items():
        if key in used:
            continue
        if key == "scenario":
            name = value
        elif key == "profile":
            kwargs["profile"] = value
        elif key.startswith("kalman."):
            kalman[key[len("kalman."):]] = value
        elif key.startswith("trajectory."):
            trajectory[key[len("trajectory."):]] = value
        else:
            kwargs[key] = value
    if kalman:
        unknown = set(kalman) - set(OPTION_NAMES)
        if unknown:
            raise ValueError(f"study {study.name}: unknown Kalman option(s) "
                             f"{', '.join(sorted(unknown))}; expected {', '.join(OPTION_NAMES)}")
        KalmanOptions(**kalman)              # validates the values
    kwargs.setdefault("profile", DEFAULT_PROFILE)
    load_scenario(name, **kwargs)            # validates names and values
    return name, kwargs, kalman


def _predictor_defaults():
    """Fingerprint of the reference predictors' defaults (a change invalidates stored points)."""
    return f"{zlib.crc32(repr(KalmanOptions()).encode()):08x}"


def point_key(params, modes, engine, seed):
    """The identity of a grid point's result: canonical JSON of what determines it (its
    parameters, modes, engine, seed and the reference predictors' default options)."""
    return json.dumps({"params": params, "modes": list(modes), "engine": engine, "seed": seed,
                       "kalman": _predictor_defaults()}, sort_keys=True, separators=(",", ":"))


def point_seed(study_seed, params):
    """Run seed of a point: from the study seed and a hash of the point's parameters."""
    digest = zlib.crc32(json.dumps(params, sort_keys=True).encode())
    return int(np.random.SeedSequence([study_seed, digest]).generate_state(1, np.uint32)[0])
