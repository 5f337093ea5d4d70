"""Study files: a grid of closed-loop runs described by data (format in ``docs/studies.md``).

A study file (``cosim/studies/<name>.json``) names a scenario, the modes, fixed run parameters
and grid axes; :func:`load_study` validates it into a :class:`Study`. Every grid point gets a
seed derived from the study's seed and the point's parameters (:func:`point_seed`), so a
point's result depends neither on the order, the worker count nor the machine that ran it.
"""

import copy
import itertools
import json
import zlib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ...controller.kalman import OPTION_NAMES, KalmanOptions
from ...physics.checks import check_choice
from ...physics.datafiles import read_json
from ..run import check_schemes
from ..scenarios import DEFAULT_PROFILE, data_file, load_scenario, shipped_names

STUDY_DIR = Path(__file__).parents[1] / "studies"
PLOT_KINDS = ("lines", "series", "surface")
_STUDY_KEYS = {"name", "description", "figure", "scenario", "modes", "parameters", "axes",
               "trajectory", "seed", "common_seed", "series", "plot", "quick", "paper", "notes"}


def available_studies():
    """Names of the shipped studies, sorted."""
    return shipped_names(STUDY_DIR)


def _clean(value):
    """A float axis value rounded to 12 significant digits (stable keys and file names)."""
    if isinstance(value, float):
        return float(f"{value:.12g}")
    return value


def axis_values(name, spec):
    """The values of one axis: a list, or {"linspace"|"logspace": [start, stop, n]}."""
    if isinstance(spec, list):
        values = spec
    elif isinstance(spec, dict) and len(spec) == 1 and next(iter(spec)) in ("linspace", "logspace"):
        kind, args = next(iter(spec.items()))
        if not (isinstance(args, list) and len(args) == 3 and int(args[2]) == args[2] >= 1):
            raise ValueError(f"axis {name!r}: {kind} needs [start, stop, count], got {args!r}")
        values = getattr(np, kind)(float(args[0]), float(args[1]), int(args[2])).tolist()
    else:
        raise ValueError(f"axis {name!r} must be a list of values or {{\"linspace\" | \"logspace\": "
                         f"[start, stop, count]}}, got {spec!r}")
    if not values:
        raise ValueError(f"axis {name!r} has no values")
    return [_clean(v) for v in values]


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
    data: dict = field(repr=False, default_factory=dict)

    def point_seed(self, params):
        """Run seed of a point (see :func:`point_seed`)."""
        return point_seed(self.seed, {k: v for k, v in params.items() if k not in self.common_seed})

    def points(self):
        """Every grid point's parameters (fixed + axes), in grid order."""
        names = list(self.axes)
        out = []
        for combo in itertools.product(*(self.axes[n] for n in names)):
            out.append({**self.parameters, **dict(zip(names, combo))})
        return out


def study_from_data(data, path=None, quick=False):
    """Build and validate a :class:`Study` from a study file's dictionary."""
    data = copy.deepcopy(data)
    where = f"study file {path}" if path else "study"
    if not isinstance(data, dict):
        raise ValueError(f"{where} must hold a JSON object")
    unknown = set(data) - _STUDY_KEYS
    if unknown:
        raise ValueError(f"{where}: unknown key(s) {', '.join(sorted(unknown))}; expected "
                         f"{', '.join(sorted(_STUDY_KEYS))}")
    for key in ("name", "scenario", "modes", "axes"):
        if key not in data:
            raise ValueError(f"{where} lacks the key {key!r}")
    if quick and data.get("quick"):
        q = data["quick"]
        data["parameters"] = {**data.get("parameters", {}), **q.get("parameters", {})}
        data["axes"] = {**data["axes"], **q.get("axes", {})}
        if "series" in q:
            data["series"] = q["series"]
    data.pop("quick", None)
    modes = [m for m in check_schemes(list(data["modes"])) if m != "ideal"]
    if not isinstance(data["axes"], dict) or not data["axes"]:
        raise ValueError(f"{where}: axes must be a non-empty object name -> values")
    axes = {name: axis_values(name, spec) for name, spec in data["axes"].items()}
    parameters = dict(data.get("parameters", {}))
    if "seed" in parameters or "seed" in axes:
        raise ValueError(f"{where}: the run seed is derived per point from the study's 'seed'; "
                         "do not set it as a parameter")
    seed = data.get("seed", 0)
    if not (isinstance(seed, int) and seed >= 0):
        raise ValueError(f"{where}: seed must be an integer >= 0, got {seed!r}")
    common = data.get("common_seed", [])
    if not (isinstance(common, list) and all(isinstance(c, str) for c in common)):
        raise ValueError(f"{where}: common_seed must be a list of parameter names, got {common!r}")
    plot = dict(data.get("plot", {}))
    plot.setdefault("kind", "lines")
    check_choice(f"plot kind in {where}", plot["kind"], PLOT_KINDS)
    series = data.get("series")
    if series is not None and not (isinstance(series, dict) and series.get("every", 0) > 0):
        raise ValueError(f"{where}: series must be {{\"every\": seconds > 0}}, got {series!r}")
    study = Study(name=str(data["name"]), description=data.get("description", ""),
                  figure=data.get("figure", ""), scenario=str(data["scenario"]), modes=modes,
                  parameters=parameters, axes=axes, trajectory=dict(data.get("trajectory", {})),
                  seed=seed, common_seed=common, series=series, plot=plot, paper=list(data.get("paper", [])),
                  notes=data.get("notes", ""), path=Path(path) if path else None, data=data)
    for point in study.points()[:1] + study.points()[-1:]:
        resolve_point(study, point)         # unknown parameters fail here, not in a worker
    return study


def load_study(name, quick=False):
    """Load a shipped study (see :func:`available_studies`) or a study file.

    Parameters
    ----------
    name : str
        Study name or path to a ``.json`` study file.
    quick : bool
        Apply the file's ``quick`` overrides (fewer realisations, a smaller grid).
    """
    path = data_file(name, STUDY_DIR, "study")
    return study_from_data(read_json(path, "study file"), path, quick)


# --- one grid point ---------------------------------------------------------------------------

def _substitute(template, params, used):
    if isinstance(template, str) and template.startswith("$"):
        name = template[1:]
        if name not in params:
            raise ValueError(f"trajectory refers to ${name}, which is neither a parameter nor an axis")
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
    names used as ``$name`` in the study's ``trajectory``; everything else is a
    :class:`~ris_predictive_control.cosim.scenarios.RunConfig` field.
    """
    used = set()
    trajectory = _substitute(study.trajectory, params, used)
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
