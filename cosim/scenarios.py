"""Scenarios (data files in ``cosim/scenarios/``) and named profiles (``cosim/profiles.json``).

Resolution order of a run's parameters, later wins: the defaults of :class:`RunConfig`, the
profile's parameters, the scenario's ``parameters``, the scenario's entry for the profile
(``profiles.<name>``, which may also change the trajectory and the duration), and finally the
caller's explicit overrides. A profile therefore only sets defaults (docs/physics.md section 9).
"""

import copy
import dataclasses
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..physics.slots import slot_ues
from ..physics import constants as k
from ..physics.checks import check_choice, check_count, check_positive, check_vector
from ..physics.datafiles import read_json
from ..plant import trajectories
from ..plant.backscatter import POWER_MODELS, REFLECTION_MODELS
from ..plant.motion import integrate_motion

SCENARIO_DIR = Path(__file__).parent / "scenarios"
PROFILE_FILE = Path(__file__).parent / "profiles.json"
DEFAULT_PROFILE = "as-printed"
MAX_TIME = 1e9                  # s: the longest duration, period or delay a run accepts

# trajectory kind -> its required keys and their shapes: int n for n numbers, "number", "text"
TRAJECTORY_KEYS = {
    "constant-acceleration": {"x0": 6, "u": 3},
    "car": {"car": "text", "p0": 3, "direction": 3},
    "acceleration-csv": {"path": "text", "p0": 3, "direction": 3},
    "drone": {"center": 3},
    "tii-csv": {"path": "text"},
    "gauss-markov": {"alpha": "number", "sigma_beta": "number", "vbar": 3, "y0": 3},
}
OPTIONAL_TRAJECTORY_KEYS = {"v0": 3, "center": 3, "t_start": "number", "t_end": "number"}
SCENARIO_KEYS = ("name", "description", "trajectory", "duration", "parameters", "profiles",
                 "windows", "ues")
PROFILE_ENTRY_KEYS = ("duration", "parameters", "trajectory")
MAX_STEPS = 1e12                # control steps of one run (far beyond any memory)
COPY_OFFSET = (0.0, 8.0, 0.0)   # m: where a TDMA run repeats a UE kind, the repeat moves over


def _refuse_unknown(where, data, known):
    unknown = sorted(set(data) - set(known))
    if unknown:
        raise ValueError(f"{where}: unknown key(s) {', '.join(map(repr, unknown))}; expected "
                         f"{', '.join(known)}")


def _is_number(x):
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def _check_value(where, key, value, shape):
    if shape == "text":
        ok = isinstance(value, str)
        expected = "a string"
    elif shape == "number":
        ok = _is_number(value)
        expected = "a number"
    else:
        ok = isinstance(value, list) and len(value) == shape and all(map(_is_number, value))
        expected = f"a list of {shape} numbers"
    if not ok:
        raise ValueError(f"{where}: {key} must be {expected}, got {value!r}")


def check_trajectory(where, trajectory):
    """Validate a trajectory spec (dict with ``kind`` and that kind's keys); ValueError if not."""
    if not isinstance(trajectory, dict):
        raise ValueError(f"{where}: trajectory must be an object, got {trajectory!r}")
    kind = check_choice(f"trajectory kind in {where}", trajectory.get("kind"), TRAJECTORY_KEYS)
    _refuse_unknown(f"{where}, {kind} trajectory", trajectory,
                    ("kind", *TRAJECTORY_KEYS[kind], *OPTIONAL_TRAJECTORY_KEYS))
    for key, shape in TRAJECTORY_KEYS[kind].items():
        if key not in trajectory:
            raise ValueError(f"{where}: a {kind} trajectory needs {key!r}")
        _check_value(where, key, trajectory[key], shape)
    for key, shape in OPTIONAL_TRAJECTORY_KEYS.items():
        if key in trajectory and key not in TRAJECTORY_KEYS[kind] and trajectory[key] is not None:
            _check_value(where, key, trajectory[key], shape)


def _check_scenario_file(path, data, profiles):
    if not isinstance(data, dict):
        raise ValueError(f"scenario file {path} lacks the key 'name' (it holds no JSON object)")
    for key in ("name", "description") + (() if "ues" in data else ("trajectory",)):
        if key not in data:
            raise ValueError(f"scenario file {path} lacks the key {key!r}")
    _refuse_unknown(f"scenario file {path}", data, SCENARIO_KEYS)
    for key in ("name", "description"):
        if not isinstance(data[key], str) or not data[key].strip():
            raise ValueError(f"scenario file {path}: {key!r} must be a non-empty string")
    for key in ("parameters", "profiles", "windows"):
        if not isinstance(data.get(key, {}), dict):
            raise ValueError(f"scenario file {path}: {key!r} must be an object")
    for name, spec in data.get("profiles", {}).items():
        if name not in profiles:
            raise ValueError(f"scenario file {path}: profiles.{name}: unknown profile; expected "
                             f"one of {', '.join(profiles)}")
        if not isinstance(spec, dict) or not isinstance(spec.get("parameters", {}), dict) \
                or not isinstance(spec.get("trajectory", {}), dict):
            raise ValueError(f"scenario file {path}: profiles.{name} must be an object with "
                             "optional 'parameters' and 'trajectory' objects")
        _refuse_unknown(f"scenario file {path}: profiles.{name}", spec, PROFILE_ENTRY_KEYS)
    for name, span in data.get("windows", {}).items():
        if not (isinstance(span, list) and len(span) == 2 and all(map(_is_number, span))
                and 0 <= span[0] < span[1] <= MAX_TIME):
            raise ValueError(f"scenario file {path}: windows.{name} must be [t0, t1] in s with "
                             f"0 <= t0 < t1 <= {MAX_TIME:g}, got {span!r}")


@dataclass
class RunConfig:
    """Every parameter of a closed-loop run (SI units). ``t_d_hat`` None means "= t_d";
    ``horizon`` (the predictors' longest look-ahead) None means max(1 s, 10 T_M). ``bits``: the
    RIS phase resolution, 1..4 or "continuous" (:func:`~ris_predictive_control.cosim.run.simulate`
    then also gives the ideal beam with those phases, and measures every loss against the ideal
    beam with continuous phase); None, the default, runs the table given (the shipped one)."""

    duration: float = 1.5
    T: float = k.T_CONTROL
    T_M: float = k.T_M
    t_d: float = k.T_D
    t_d_hat: float = None
    sigma_n: float = 0.0
    power: str = "coherent"
    reflection: str = "ideal"
    M: int = k.RIS_M
    N: int = k.RIS_N
    frequency: float = k.FREQUENCY
    r_tx: tuple = k.R_TX
    p_tx: float = k.P_TX
    q: float = k.BS_PATTERN_Q
    seed: int = 0
    realizations: int = 1
    jitter: float = 0.0
    dropout: float = 0.0
    horizon: float = None
    K: int = 1
    slot: float = k.SLOT
    switch_ahead: bool = True
    bits: object = None

    # default look-ahead cap: the FMU's 1 s, or ten fix periods when T_M is long
    HORIZON_PERIODS = 10
    # field -> (unit, lower bound: "> 0" or ">= 0", upper bound or None); every time is at most
    # MAX_TIME, the other bounds are the controller FMU's own limits (physics/constants.py)
    LIMITS = {"duration": ("s", "> 0", MAX_TIME), "T": ("s", "> 0", MAX_TIME),
              "T_M": ("s", "> 0", MAX_TIME), "t_d": ("s", ">= 0", MAX_TIME),
              "t_d_hat": ("s", ">= 0", MAX_TIME), "horizon": ("s", "> 0", None),
              "jitter": ("s", ">= 0", MAX_TIME), "sigma_n": ("m", ">= 0", k.MAX_COORDINATE),
              "frequency": ("Hz", "> 0", k.MAX_FREQUENCY), "p_tx": ("W", "> 0", None),
              "q": ("", ">= 0", None), "dropout": ("", ">= 0", None),
              "slot": ("s", "> 0", MAX_TIME)}
    COUNTS = {"M": k.MAX_CELLS_PER_AXIS, "N": k.MAX_CELLS_PER_AXIS, "realizations": None,
              "K": k.MAX_UES}

    @classmethod
    def check_field(cls, name, value, label=None):
        """Validate one field's value (``label``: how to name it, e.g. a command-line option);
        returns it converted, or raises a ValueError naming ``label`` and the limits."""
        label = label or name
        if name in cls.COUNTS:
            return check_count(label, value, cls.COUNTS[name])
        if name == "seed":
            if not (_is_number(value) and np.isfinite(value) and int(value) == value
                    and value >= 0):
                raise ValueError(f"{label} must be an integer >= 0, got {value!r}")
            return int(value)
        if name == "r_tx":
            r_tx = check_vector(label, value, "m", k.MAX_COORDINATE)
            if not np.any(r_tx):
                raise ValueError(f"{label} must not be the RIS centre (0, 0, 0): the BS points "
                                 "its beam at the RIS centre from r_tx")
            return tuple(float(x) for x in r_tx)
        if name in cls.LIMITS:
            unit, lower, upper = cls.LIMITS[name]
            value = check_positive(label, value, unit, allow_zero=lower == ">= 0",
                                   maximum=upper)
            if name == "dropout" and value >= 1:
                raise ValueError(f"{label} must be a probability in [0, 1), got {value!r}")
            return value
        if name == "switch_ahead":
            if not isinstance(value, (bool, np.bool_)):
                raise ValueError(f"{label} must be true or false, got {value!r}")
            return bool(value)
        if name == "bits":
            if value is None or value == "continuous" or (
                    isinstance(value, (int, np.integer)) and not isinstance(value, bool)
                    and 1 <= value <= k.LUT_MAX_STATE_BITS):
                return value if value is None or isinstance(value, str) else int(value)
            raise ValueError(f"{label} must be an integer in 1..{k.LUT_MAX_STATE_BITS} or "
                             f"'continuous', got {value!r}")
        if name in ("power", "reflection"):
            return check_choice(f"{name} model", value,
                                POWER_MODELS if name == "power" else REFLECTION_MODELS)
        raise ValueError(f"unknown run parameter {name}")

    def __post_init__(self):
        if self.t_d_hat is None:
            self.t_d_hat = self.t_d
        if self.horizon is None and _is_number(self.T_M):
            self.horizon = max(k.HORIZON, self.HORIZON_PERIODS * self.T_M)
        for f in dataclasses.fields(self):
            setattr(self, f.name, self.check_field(f.name, getattr(self, f.name)))
        if self.M * self.N > k.MAX_CELLS:
            raise ValueError(f"M * N must be <= {k.MAX_CELLS} (the controller FMU's limit), got "
                             f"{self.M} x {self.N}")
        if not self.duration / self.T <= MAX_STEPS:
            raise ValueError(f"duration / T must be at most {MAX_STEPS:g} control steps, got "
                             f"{self.duration:g} s / {self.T:g} s")
        if self.duration < self.T:
            raise ValueError(f"duration must be at least one control period T = {self.T:g} s, "
                             f"got {self.duration:g} s (the run would have no step)")

    @property
    def n_steps(self):
        """Number of control steps K = round(duration / T)."""
        return int(round(self.duration / self.T))

    def as_dict(self):
        """Every parameter as a plain dictionary (for summary.json)."""
        return dataclasses.asdict(self)


def load_profiles():
    """The named profiles: dict name -> {"description", "parameters"}."""
    return read_json(PROFILE_FILE, "profile file")


def shipped_names(folder):
    """Names of the shipped data files (``*.json``) in ``folder``, sorted."""
    return sorted(p.stem for p in Path(folder).glob("*.json"))


def data_file(name, folder, what):
    """A path to a ``.json`` file, or the shipped ``folder/<name>.json``; ValueError naming the
    shipped ones otherwise (``what``: "scenario", "study"). A name that looks like a path (it
    has a folder part or ends in .json) must be an existing regular file."""
    name = os.fspath(name) if isinstance(name, os.PathLike) else name
    if not isinstance(name, str) or not name:
        raise ValueError(f"no {what} given (a name or a path to a {what} .json file)")
    path = Path(name)
    shipped = Path(folder) / f"{name}.json"
    if path.parent == Path(".") and path.suffix != ".json" and shipped.is_file():
        return shipped
    if path.suffix == ".json" or path.parent != Path(".") or path.exists():
        if not path.exists():
            raise ValueError(f"{what} file {path}: no such file")
        if not path.is_file():
            raise ValueError(f"{what} file {path}: not a regular file (a folder, a FIFO or a "
                             "device)")
        return path
    raise ValueError(f"unknown {what} {name!r}; available: {', '.join(shipped_names(folder))} "
                     f"(or a path to a {what} .json file)")


def available_scenarios():
    """Names of the shipped scenarios, sorted."""
    return shipped_names(SCENARIO_DIR)


@dataclass
class Scenario:
    """A resolved scenario: its trajectory spec and every run parameter."""

    name: str
    description: str
    profile: str
    trajectory: dict
    config: RunConfig
    windows: dict = field(default_factory=dict)
    base_dir: Path = SCENARIO_DIR
    ues: list = None    # TDMA: the UE kinds [(scenario name, trajectory, base_dir)], in turn

    def ue_kinds(self):
        """The trajectory (and its folder) of each of the run's K UEs: the scenario's ``ues``
        in turn (UE k the (k - 1) mod len(ues)-th), or the scenario's own trajectory for all."""
        kinds = self.ues or [(self.name, self.trajectory, self.base_dir)]
        return [kinds[i % len(kinds)] for i in range(self.config.K)]

    @property
    def stochastic(self):
        """True when a trajectory itself is random (a new path per realisation)."""
        return any(tr["kind"] == "gauss-markov" for _, tr, _ in self.ue_kinds())

    def step_times(self):
        """Control instants t_k = k T, s, shape (K,)."""
        return np.arange(self.config.n_steps) * self.config.T

    def motion(self, rng=None, ue=1):
        """The drive of UE ``ue`` (1..K): ("acceleration", x0 (6,), a (K, 3)) or ("position",
        p (K, 3)). The j-th repeat of a UE kind (j = (ue - 1) // len(kinds)) is displaced by j
        COPY_OFFSET, so that no two UEs share a path."""
        kind, x0, *drive = self._motion(rng, ue)
        repeat = (ue - 1) // len(self.ues or [None])
        if repeat:
            x0 = x0 + repeat * np.asarray(COPY_OFFSET + ((0.0,) * 3 if kind == "acceleration"
                                                         else ()))
        return (kind, x0, *drive)

    def _motion(self, rng, ue):
        _, tr, base_dir = self.ue_kinds()[ue - 1]
        cfg, t = self.config, self.step_times()
        kind = tr["kind"]
        if kind == "constant-acceleration":
            return "acceleration", np.asarray(tr["x0"], float), np.tile(np.asarray(tr["u"], float),
                                                                      (len(t), 1))
        if kind in ("car", "acceleration-csv"):
            if kind == "car":
                a = trajectories.car_acceleration(t, trajectories.load_car_parameters(tr["car"]))
            else:
                a = trajectories.load_acceleration_csv(base_dir / tr["path"], t)
            x0 = np.concatenate([tr["p0"], tr.get("v0", [0.0, 0.0, 0.0])])
            return "acceleration", x0, np.outer(a, tr["direction"])
        if kind == "drone":
            return "position", trajectories.drone_positions(t, tr["center"])
        if kind == "tii-csv":
            _, p = trajectories.load_tii_csv(base_dir / tr["path"], tr.get("t_start", 29.0),
                                             tr.get("t_end", 35.0), tr.get("center"), cfg.T)
            if len(p) < len(t):
                raise ValueError(f"{tr['path']} covers {len(p) * cfg.T:g} s, the run needs "
                                 f"{cfg.duration:g} s")
            return "position", p[:len(t)]
        if kind == "gauss-markov":
            return "position", trajectories.gauss_markov_positions(
                len(t), cfg.T, tr["alpha"], tr["sigma_beta"], tr["vbar"], tr["y0"], rng)
        raise ValueError(f"scenario {self.name}: unknown trajectory kind {kind!r}")

    def ue_paths(self, T=None, rng=None):
        """(t (K,), [p (K, 3)] per UE): control instants (s) and each UE's true path (m), drawn
        in UE order (``rng`` drives the random trajectories); ``T`` overrides the step."""
        scenario = self if T is None else with_overrides(self, T=T)
        paths = [motion_path(scenario.motion(rng, ue), scenario.config.T)
                 for ue in range(1, scenario.config.K + 1)]
        return scenario.step_times(), paths

    def true_positions(self, T=None, rng=None):
        """(t (K,), p (K, 3)): control instants (s) and the true path (m) of the UE that
        receives at each step (the one the BS schedules: :func:`receiving_path`).

        ``T`` overrides the step; ``rng`` drives a random trajectory (Gauss-Markov).
        """
        t, paths = self.ue_paths(T, rng)
        return t, receiving_path(self.config, t, paths)


def motion_path(motion, T):
    """The path (K, 3) m of a drive from :meth:`Scenario.motion`: its positions, or the motion
    model integrated from its acceleration at step ``T``."""
    if motion[0] == "acceleration":
        return integrate_motion(motion[1], motion[2], T)[0]
    return motion[1]


def receiving_ues(config, t):
    """The UE (1..K) the BS serves at each time of ``t``: the round-robin schedule's slot."""
    return slot_ues(t, config.K, config.slot)


def receiving_path(config, t, paths):
    """The path of the receiving UE, step by step, from the paths of every UE."""
    if len(paths) == 1:
        return paths[0]
    ue = receiving_ues(config, t)
    return np.stack(paths)[ue - 1, np.arange(len(t))]


def with_overrides(scenario, **overrides):
    """A copy of ``scenario`` with run parameters replaced (validated again)."""
    new = copy.copy(scenario)
    new.config = RunConfig(**{**scenario.config.as_dict(), **overrides})
    return new


def load_scenario(name, profile=DEFAULT_PROFILE, trajectory=None, **overrides):
    """Load and resolve a scenario.

    Parameters
    ----------
    name : str
        A shipped scenario (see :func:`available_scenarios`) or a path to a scenario file.
    profile : {'as-printed', 'paper-fit'}
        Named profile (sets defaults only).
    trajectory : dict, optional
        Keys replacing those of the scenario's trajectory (e.g. a drone ``center``).
    **overrides
        Any :class:`RunConfig` field; None values are ignored.

    Returns
    -------
    Scenario
    """
    profiles = load_profiles()
    check_choice("profile", profile, tuple(profiles))
    path = data_file(name, SCENARIO_DIR, "scenario")
    data = read_json(path, "scenario file")
    _check_scenario_file(path, data, profiles)
    specific = data.get("profiles", {}).get(profile, {})
    ues = _ue_kinds(path, data, profile)
    if ues and ("trajectory" in data or "trajectory" in specific or trajectory):
        raise ValueError(f"scenario {data['name']}: a TDMA scenario's UEs follow the "
                         "trajectories of its 'ues'; it takes no trajectory of its own")
    if ues:
        traj = ues[0][1]
    else:
        check_trajectory(f"scenario file {path}", data["trajectory"])
        traj = {**data["trajectory"], **specific.get("trajectory", {}), **(trajectory or {})}
        check_trajectory(f"scenario {data['name']} ({profile})", traj)
    params = {**profiles[profile]["parameters"], **data.get("parameters", {}),
              **specific.get("parameters", {})}
    for source in (data, specific):
        if "duration" in source:
            params["duration"] = source["duration"]
    params.update({key: v for key, v in overrides.items() if v is not None})
    unknown = set(params) - {f.name for f in dataclasses.fields(RunConfig)}
    if unknown:
        raise ValueError(f"unknown run parameter(s) {', '.join(sorted(unknown))}")
    windows = {w: tuple(span) for w, span in data.get("windows", {}).items()}
    return Scenario(data["name"], data["description"], profile, traj, RunConfig(**params),
                    windows, path.parent, ues)


def _ue_kinds(path, data, profile):
    """The UE kinds of a TDMA scenario (its ``ues``: names of scenarios whose trajectories, for
    the same profile, the UEs follow in turn), or None."""
    if "ues" not in data:
        return None
    names = data["ues"]
    if not (isinstance(names, list) and names and all(isinstance(n, str) for n in names)):
        raise ValueError(f"scenario file {path}: 'ues' must be a non-empty list of scenario "
                         "names")
    kinds = []
    for name in names:
        if data_file(name, SCENARIO_DIR, "scenario") == path \
                or "ues" in read_json(data_file(name, SCENARIO_DIR, "scenario"), "scenario"):
            raise ValueError(f"scenario file {path}: ues: {name!r} is itself a TDMA scenario")
        ue = load_scenario(name, profile)
        kinds.append((ue.name, ue.trajectory, ue.base_dir))
    return kinds
