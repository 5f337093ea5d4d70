"""Trajectory sources for the UE scenarios UE2 (cars), UE3 (drone) and UE4 (Gauss-Markov).

Every source is a plain numpy function of a time grid (or a step count) that returns
accelerations (m/s^2) or positions (m); the UE motion block and the co-simulation masters
consume them. See ``docs/physics.md`` section 10 for the modelling decisions.

- UE2: :func:`car_acceleration` / :func:`car_speed`, a physical surrogate of the measured
  0-100 km/h tests (parameters in ``data/cars.json``, read by :func:`load_car_parameters`),
  or a user's own a(t) profile read by :func:`load_acceleration_csv`.
- UE3: :func:`drone_positions` / :func:`drone_kinematics`, a synthetic aggressive racing
  loop standing in for TII flight 18a (29-35 s), and :func:`load_tii_csv` for the real
  dataset's CSV files.
- UE4: :func:`gauss_markov_positions` / :func:`gauss_markov_kinematics`.
"""

import math
from pathlib import Path

import numpy as np

from ..physics.checks import check_count, check_positive, check_vector
from ..physics.datafiles import check_increasing, read_csv, read_json

# ---------------------------------------------------------------------------------------
# Defaults and constants
# ---------------------------------------------------------------------------------------
GRAVITY_MPS2 = 9.81
"""Gravitational acceleration used by the rolling resistance (m/s^2)."""

DEFAULT_STEP_S = 1e-3
"""Default simulation step T (s), paper Table II."""

TIME_TOLERANCE_S = 1e-9
"""Slack (s) allowed when a time grid is compared with a span it must lie in."""

UNIFORM_STEP_RTOL = 1e-6
"""Relative deviation of a time step from the mean step still counted as uniform."""

CARS_JSON_PATH = Path(__file__).parent / "data" / "cars.json"
"""Package data file holding the car surrogate parameters."""

CAR_PARAMETER_KEYS = (
    "launch_coefficient_mps4",
    "a_max_mps2",
    "power_W",
    "mass_kg",
    "rolling_resistance_coefficient",
    "drag_area_m2",
    "air_density_kgpm3",
    "shift_times_s",
    "shift_gap_s",
)
"""Keys every car entry needs besides its ``description``."""

ZERO_TO_100_KMH_MPS = 100.0 / 3.6
"""Target speed of the 0-100 km/h test (m/s)."""

ACCEL_CSV_COLUMNS = ("time_s", "accel_mps2")
"""Header of a user acceleration profile CSV."""

DRONE_SPAN_S = 6.0
"""Duration of the synthetic drone trajectory (s), like the 29-35 s window of flight 18a."""

DRONE_CENTER_M = (20.0, 0.0, -10.0)
"""Default centre (mean position) of the drone trajectory (m): 20 m in front of the RIS,
10 m below it (paper section on UE3)."""

DRONE_HARMONICS = (
    # (axis, harmonic n of 1/DRONE_SPAN_S, amplitude m, phase rad)
    (1, 1, 15.0, 0.0),
    (1, 3, 1.0, 0.0),
    (0, 2, 8.0, 0.0),
    (0, 4, -1.5, 0.0),
    (2, 1, 1.5, 0.6),
    (2, 3, 0.8, 0.0),
)
"""Sinusoids of the synthetic drone loop: a figure-eight (lemniscate) lap, the track shape of
the TII dataset, long along y; peak speed 23.1 m/s, peak acceleration 55.2 m/s^2."""

TII_TIME_COLUMN = "elapsed_time"
"""Time column of the TII drone-racing CSV files (s)."""

TII_POSITION_COLUMNS = ("drone_x", "drone_y", "drone_z")
"""Motion-capture position columns of the TII drone-racing CSV files (m)."""

TII_T_START_S = 29.0
"""Start of the paper's window of TII flight 18a (s)."""

TII_T_END_S = 35.0
"""End of the paper's window of TII flight 18a (s)."""

TII_SPLINE_MARGIN_SAMPLES = 8
"""Samples kept on either side of the window (where the file has them) so the spline's end
conditions do not distort the window's edges."""

GM_MEAN_VELOCITY_MPS = (20.0, -20.0, 0.0)
"""Default mean (and initial) velocity vbar of the Gauss-Markov model (m/s)."""

GM_INITIAL_POSITION_M = (10.0, 50.0, -30.0)
"""Default initial position y[0] of the Gauss-Markov model (m)."""


# ---------------------------------------------------------------------------------------
# Input checks
# ---------------------------------------------------------------------------------------
def _as_time_vector(t, name="t"):
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size == 0:
        raise ValueError(f"{name} must be a non-empty 1-D array of times in s, got shape {t.shape}")
    if not np.all(np.isfinite(t)):
        raise ValueError(f"{name} contains NaN or infinite times")
    return t


def _uniform_step(t):
    """Return the step T = t[1] - t[0] (s) of a uniform grid starting at 0, or raise ValueError."""
    if t.size < 2:
        raise ValueError("t needs at least two samples to define the step T")
    if abs(t[0]) > TIME_TOLERANCE_S:
        raise ValueError(f"t must start at 0 s, got t[0] = {t[0]:g} s")
    step = t[1] - t[0]  # exactly T for t = arange(K) * T, as the UE motion block uses
    if step <= 0.0:
        raise ValueError("t must be increasing (a positive step T)")
    if np.max(np.abs(np.diff(t) - step)) > UNIFORM_STEP_RTOL * step:
        raise ValueError(f"t must have uniform steps; the first step is {step:g} s")
    return step


# ---------------------------------------------------------------------------------------
# UE2: cars
# ---------------------------------------------------------------------------------------
def _check_car_parameters(params, name="params"):
    if not isinstance(params, dict):
        raise ValueError(f"{name} must be a dict of car parameters, got {type(params).__name__}")
    missing = [key for key in CAR_PARAMETER_KEYS if key not in params]
    if missing:
        raise ValueError(f"{name} lacks the keys {missing}; a car needs {list(CAR_PARAMETER_KEYS)}")
    positive = ("launch_coefficient_mps4", "a_max_mps2", "power_W", "mass_kg")
    for key in CAR_PARAMETER_KEYS:
        if key != "shift_times_s":
            check_positive(f"{name}[{key!r}]", params[key], allow_zero=key not in positive)
    shifts = params["shift_times_s"]
    if not isinstance(shifts, (list, tuple)):
        raise ValueError(f"{name}['shift_times_s'] must be a list of times >= 0 s, got {shifts!r}")
    for s in shifts:
        check_positive(f"{name}['shift_times_s']", s, "s", allow_zero=True)


def load_car_parameters(name, path=None):
    """Read one car's surrogate parameters from a cars JSON file.

    Parameters
    ----------
    name : str
        Entry to read, e.g. ``"diesel"`` or ``"electric"``.
    path : str or pathlib.Path, optional
        JSON file; default :data:`CARS_JSON_PATH` (the package's ``data/cars.json``).

    Returns
    -------
    params : dict
        The entry: ``description`` (one line) and the keys of :data:`CAR_PARAMETER_KEYS`,
        with units in their names (``launch_coefficient_mps4`` is c in m/s^4,
        ``a_max_mps2`` m/s^2, ``power_W`` W, ``mass_kg`` kg, ``drag_area_m2`` CdA in m^2,
        ``air_density_kgpm3`` kg/m^3, ``shift_times_s`` s, ``shift_gap_s`` s;
        ``rolling_resistance_coefficient`` is dimensionless).

    Raises
    ------
    ValueError
        If the file is not valid JSON, the entry does not exist, or a parameter is missing
        or invalid.
    """
    path = CARS_JSON_PATH if path is None else Path(path)
    cars = read_json(path, "car parameter file")
    if not isinstance(cars, dict):
        raise ValueError(f"{path}: expected a JSON object of cars by name")
    if name not in cars:
        raise ValueError(f"{path}: no car named {name!r}; available: {sorted(cars)}")
    params = cars[name]
    if not isinstance(params, dict) or not isinstance(params.get("description"), str):
        raise ValueError(f"{path}: car {name!r} needs a 'description' string")
    _check_car_parameters(params, name=f"{path}: car {name!r}")
    return dict(params)


def car_kinematics(t, params):
    """Acceleration and speed of the 0-100 km/h car surrogate (docs/physics.md section 10).

    a[k] = min(c t_k^2, a_max, P / (m v[k])) - c_r g - rho CdA v[k]^2 / (2 m), the drive
    term (the min) being 0 during a gear-shift gap [t_s, t_s + gap). The speed follows the
    UE motion block's discretisation, v[0] = 0, v[k+1] = v[k] + a[k] T. The power term is
    +inf at v = 0. A car does not roll backwards: where the resistances would make v
    negative, a[k] is clamped so that v[k+1] = 0.

    Parameters
    ----------
    t : array_like, shape (K,)
        Uniform time grid in s starting at 0, K >= 2 (step T = t[1] - t[0]).
    params : dict
        One car entry, as returned by :func:`load_car_parameters`.

    Returns
    -------
    a : ndarray, shape (K,)
        Longitudinal acceleration in m/s^2.
    v : ndarray, shape (K,)
        Speed in m/s, v[k] at t[k].

    Raises
    ------
    ValueError
        If t is not a uniform grid starting at 0 or a parameter is missing or invalid.
    """
    t = _as_time_vector(t)
    step = _uniform_step(t)
    _check_car_parameters(params)
    mass = float(params["mass_kg"])
    power = float(params["power_W"])
    rolling = float(params["rolling_resistance_coefficient"]) * GRAVITY_MPS2
    drag = float(params["air_density_kgpm3"]) * float(params["drag_area_m2"]) / (2.0 * mass)

    # Drive limits that do not depend on v: launch ramp c t^2 and traction a_max; 0 in a gap.
    ramp = np.minimum(float(params["launch_coefficient_mps4"]) * t**2, float(params["a_max_mps2"]))
    gap = float(params["shift_gap_s"])
    for shift in params["shift_times_s"]:
        ramp[(t >= shift) & (t < shift + gap)] = 0.0

    accel = np.empty_like(t)
    speed = np.empty_like(t)
    v = 0.0
    for k in range(t.size):
        power_limit = power / (mass * v) if v > 0.0 else math.inf
        a = min(ramp[k], power_limit) - rolling - drag * v * v
        if v + a * step < 0.0:
            a = -v / step if v > 0.0 else 0.0
        accel[k] = a
        speed[k] = v
        v = max(v + a * step, 0.0)  # the max only absorbs rounding of -v/step * step
    return accel, speed


def car_acceleration(t, params):
    """Acceleration of the car surrogate; see :func:`car_kinematics`.

    Parameters
    ----------
    t : array_like, shape (K,)
        Uniform time grid in s starting at 0.
    params : dict
        One car entry, as returned by :func:`load_car_parameters`.

    Returns
    -------
    a : ndarray, shape (K,)
        Acceleration in m/s^2.
    """
    return car_kinematics(t, params)[0]


def car_speed(t, params):
    """Speed of the car surrogate; see :func:`car_kinematics`.

    Parameters
    ----------
    t : array_like, shape (K,)
        Uniform time grid in s starting at 0.
    params : dict
        One car entry, as returned by :func:`load_car_parameters`.

    Returns
    -------
    v : ndarray, shape (K,)
        Speed in m/s.
    """
    return car_kinematics(t, params)[1]


def time_to_speed(t, v, target=ZERO_TO_100_KMH_MPS):
    """First time a speed profile reaches a target speed (e.g. the 0-100 km/h time).

    Parameters
    ----------
    t : array_like, shape (K,)
        Times in s, increasing.
    v : array_like, shape (K,)
        Speeds in m/s at t.
    target : float, optional
        Target speed in m/s; default 100 km/h.

    Returns
    -------
    float
        Time in s, linearly interpolated between the two samples around the crossing.

    Raises
    ------
    ValueError
        If the shapes differ or the target is never reached.
    """
    t = _as_time_vector(t)
    v = np.asarray(v, dtype=float)
    if v.shape != t.shape:
        raise ValueError(f"v must have the shape of t {t.shape}, got {v.shape}")
    reached = np.flatnonzero(v >= target)
    if reached.size == 0:
        raise ValueError(f"the speed never reaches {target:g} m/s (maximum {np.max(v):g} m/s)")
    k = reached[0]
    if k == 0:
        return float(t[0])
    return float(t[k - 1] + (target - v[k - 1]) * (t[k] - t[k - 1]) / (v[k] - v[k - 1]))


def _read_acceleration_csv(path):
    data, lines = read_csv(path, ACCEL_CSV_COLUMNS, "acceleration profile")
    check_increasing(path, ACCEL_CSV_COLUMNS[0], data[:, 0], lines)
    return data[:, 0], data[:, 1]


def load_acceleration_csv(path, t):
    """Read a user's acceleration profile a(t) and interpolate it onto a time grid.

    The file is a CSV with the header ``time_s,accel_mps2`` and one ``time,acceleration``
    row per line (s, m/s^2), times strictly increasing; blank lines and lines starting with
    ``#`` are ignored.

    Parameters
    ----------
    path : str or pathlib.Path
        The CSV file.
    t : array_like, shape (K,)
        Times in s at which a is wanted; they must lie within the file's time range.

    Returns
    -------
    a : ndarray, shape (K,)
        Acceleration in m/s^2, linearly interpolated.

    Raises
    ------
    ValueError
        If the file is malformed (the message names the line and what was expected) or t
        leaves the file's time range.
    """
    t = _as_time_vector(t)
    times, accels = _read_acceleration_csv(path)
    t_min, t_max = float(np.min(t)), float(np.max(t))
    if t_min < times[0] - TIME_TOLERANCE_S or t_max > times[-1] + TIME_TOLERANCE_S:
        raise ValueError(
            f"{path}: the time grid needs a(t) on [{t_min:g}, {t_max:g}] s but the file gives "
            f"[{times[0]:g}, {times[-1]:g}] s"
        )
    return np.interp(np.clip(t, times[0], times[-1]), times, accels)


# ---------------------------------------------------------------------------------------
# UE3: drone
# ---------------------------------------------------------------------------------------
def drone_kinematics(t, center=DRONE_CENTER_M):
    """Position, velocity and acceleration of the synthetic aggressive racing drone.

    A figure-eight lap of :data:`DRONE_SPAN_S` s built from the sinusoids in
    :data:`DRONE_HARMONICS` (integer harmonics of 1/span, so it is smooth, C-infinity, and
    its time average over the span is exactly ``center``; so is the mean over a uniform
    grid of [0, span) without the end point). The long motion is along y (the paper swaps
    the dataset's x and y). Peak speed 23.1 m/s, peak acceleration 55.2 m/s^2, which exceed
    the 21 m/s and 52 m/s^2 of TII flight 18a, 29-35 s.

    Parameters
    ----------
    t : array_like, shape (K,)
        Times in s within [0, :data:`DRONE_SPAN_S`].
    center : array_like, shape (3,), optional
        Mean position over the span in m; default :data:`DRONE_CENTER_M`.

    Returns
    -------
    p : ndarray, shape (K, 3)
        Position in m.
    v : ndarray, shape (K, 3)
        Velocity in m/s.
    a : ndarray, shape (K, 3)
        Acceleration in m/s^2.

    Raises
    ------
    ValueError
        If t leaves [0, span] or center is not 3 finite numbers.
    """
    t = _as_time_vector(t)
    center = check_vector("center", center, "m")
    if np.min(t) < -TIME_TOLERANCE_S or np.max(t) > DRONE_SPAN_S + TIME_TOLERANCE_S:
        raise ValueError(
            f"the drone trajectory is defined on [0, {DRONE_SPAN_S}] s; t covers "
            f"[{np.min(t):g}, {np.max(t):g}] s"
        )
    p = np.tile(center, (t.size, 1))
    v = np.zeros((t.size, 3))
    a = np.zeros((t.size, 3))
    for axis, harmonic, amplitude, phase in DRONE_HARMONICS:
        omega = 2.0 * np.pi * harmonic / DRONE_SPAN_S
        angle = omega * t + phase
        p[:, axis] += amplitude * np.sin(angle)
        v[:, axis] += amplitude * omega * np.cos(angle)
        a[:, axis] -= amplitude * omega**2 * np.sin(angle)
    return p, v, a


def drone_positions(t, center=DRONE_CENTER_M):
    """Position of the synthetic aggressive racing drone; see :func:`drone_kinematics`.

    Parameters
    ----------
    t : array_like, shape (K,)
        Times in s within [0, :data:`DRONE_SPAN_S`].
    center : array_like, shape (3,), optional
        Mean position over the span in m; default :data:`DRONE_CENTER_M`.

    Returns
    -------
    p : ndarray, shape (K, 3)
        Position in m.
    """
    return drone_kinematics(t, center)[0]


def _read_tii_csv(path):
    """Return (elapsed_time (n,), positions (n, 3) as drone_x, drone_y, drone_z)."""
    data, lines = read_csv(path, (TII_TIME_COLUMN,) + TII_POSITION_COLUMNS, "TII CSV",
                           exact=False)
    check_increasing(path, TII_TIME_COLUMN, data[:, 0], lines)
    return data[:, 0], data[:, 1:]


def load_tii_csv(path, t_start=TII_T_START_S, t_end=TII_T_END_S, center=None, T=DEFAULT_STEP_S):
    """Read a TII drone-racing-dataset CSV and resample a window of it for the UE3 scenario.

    Uses the columns ``elapsed_time`` (s) and ``drone_x``, ``drone_y``, ``drone_z`` (m) among
    any others; the dataset is sampled at 500 Hz. The window [t_start, t_end] is selected,
    x and y are swapped (so the dataset's long motion runs along y), and a cubic spline
    through the samples is evaluated every T from 0 (t = 0 is t_start).

    Parameters
    ----------
    path : str or pathlib.Path
        The CSV file (one flight of the dataset).
    t_start, t_end : float, optional
        Window in s of ``elapsed_time``; default 29-35 s (the paper's window of flight 18a).
    center : array_like, shape (3,), optional
        If given, the trajectory is translated so its mean position (over the output
        samples) is ``center`` in m.
    T : float, optional
        Output step in s; default 1 ms.

    Returns
    -------
    t : ndarray, shape (K,)
        Times in s, ``t[k] = k T``, K = floor((t_end - t_start) / T) + 1.
    p : ndarray, shape (K, 3)
        Positions in m as [drone_y, drone_x, drone_z] (translated if ``center`` is given).

    Raises
    ------
    ValueError
        If a required column is missing, a value is not a number, the time does not increase
        strictly, the window is empty or lies outside the file's time range, or T <= 0.
    """
    t_start, t_end = float(t_start), float(t_end)
    step = check_positive("T", T, "s")
    if not (math.isfinite(t_start) and math.isfinite(t_end) and t_end > t_start):
        raise ValueError(f"the window needs t_end > t_start, got [{t_start:g}, {t_end:g}] s")
    if center is not None:
        center = check_vector("center", center, "m")
    time, xyz = _read_tii_csv(path)
    if t_start < time[0] - TIME_TOLERANCE_S or t_end > time[-1] + TIME_TOLERANCE_S:
        raise ValueError(
            f"{path}: the window [{t_start:g}, {t_end:g}] s lies outside the file's "
            f"{TII_TIME_COLUMN} range [{time[0]:g}, {time[-1]:g}] s"
        )
    first = max(np.searchsorted(time, t_start, side="right") - 1 - TII_SPLINE_MARGIN_SAMPLES, 0)
    last = min(np.searchsorted(time, t_end, side="left") + 1 + TII_SPLINE_MARGIN_SAMPLES, time.size)
    swapped = xyz[first:last][:, [1, 0, 2]]
    from scipy.interpolate import CubicSpline      # scipy on first use: not in every run
    spline = CubicSpline(time[first:last] - t_start, swapped, axis=0)
    n_out = int(math.floor((t_end - t_start) / step + TIME_TOLERANCE_S)) + 1
    t = np.arange(n_out) * step
    p = spline(t)
    if center is not None:
        p += center - p.mean(axis=0)
    return t, p


# ---------------------------------------------------------------------------------------
# UE4: Gauss-Markov
# ---------------------------------------------------------------------------------------
def gauss_markov_kinematics(n_steps, T, alpha, sigma_beta, vbar=GM_MEAN_VELOCITY_MPS,
                            y0=GM_INITIAL_POSITION_M, rng=None):
    """Positions and velocities of the Gauss-Markov mobility model (paper UE4).

    v[0] = vbar, v[k] = alpha v[k-1] + (1 - alpha) vbar + sqrt(1 - alpha^2) beta[k] with
    beta[k] ~ N(0, sigma_beta^2 I); y[0] = y0, y[k] = y[k-1] + v[k] T. alpha = 1 is full
    memory (constant velocity vbar), alpha = 0 none (v = vbar + beta, white). The deviation
    w = v - vbar is the first-order IIR filter w[k] = alpha w[k-1] + sqrt(1 - alpha^2)
    beta[k], run with :func:`scipy.signal.lfilter`; its stationary standard deviation is
    sigma_beta for every alpha < 1.

    Parameters
    ----------
    n_steps : int
        Number of samples K >= 1 (k = 0 .. K-1).
    T : float
        Step in s, > 0.
    alpha : float
        Memory factor in [0, 1].
    sigma_beta : float
        Standard deviation of beta per axis in m/s, >= 0.
    vbar : array_like, shape (3,), optional
        Mean and initial velocity in m/s; default :data:`GM_MEAN_VELOCITY_MPS`.
    y0 : array_like, shape (3,), optional
        Initial position in m; default :data:`GM_INITIAL_POSITION_M`.
    rng : numpy.random.Generator or int or None, optional
        Random generator or seed (anything :func:`numpy.random.default_rng` accepts). All
        beta are drawn at once as ``rng.standard_normal((K - 1, 3))``.

    Returns
    -------
    p : ndarray, shape (K, 3)
        Positions y[k] in m.
    v : ndarray, shape (K, 3)
        Velocities v[k] in m/s.

    Raises
    ------
    ValueError
        If n_steps < 1 or not an integer, T <= 0, alpha outside [0, 1], sigma_beta < 0, or
        vbar / y0 are not 3 finite numbers.
    """
    n_steps = check_count("n_steps", n_steps)
    step = check_positive("T", T, "s")
    alpha = float(alpha)
    if not 0.0 <= alpha <= 1.0:
        raise ValueError(f"alpha must lie in [0, 1], got {alpha!r}")
    sigma_beta = check_positive("sigma_beta", sigma_beta, "m/s", allow_zero=True)
    vbar = check_vector("vbar", vbar, "m/s")
    y0 = check_vector("y0", y0, "m")
    rng = np.random.default_rng(rng)

    beta = sigma_beta * rng.standard_normal((n_steps - 1, 3))
    deviation = np.zeros((n_steps, 3))
    if n_steps > 1:
        from scipy.signal import lfilter       # scipy.signal imports scipy.stats (~0.5 s)
        deviation[1:] = lfilter([math.sqrt(1.0 - alpha**2)], [1.0, -alpha], beta, axis=0)
    v = vbar + deviation
    # y[k] = y[k-1] + v[k] T, accumulated in the recursion's order.
    p = np.cumsum(np.vstack([y0, v[1:] * step]), axis=0)
    return p, v


def gauss_markov_positions(n_steps, T, alpha, sigma_beta, vbar=GM_MEAN_VELOCITY_MPS,
                           y0=GM_INITIAL_POSITION_M, rng=None):
    """Positions of the Gauss-Markov mobility model; see :func:`gauss_markov_kinematics`.

    Parameters
    ----------
    n_steps : int
        Number of samples K >= 1.
    T : float
        Step in s, > 0.
    alpha : float
        Memory factor in [0, 1].
    sigma_beta : float
        Standard deviation of beta per axis in m/s, >= 0.
    vbar : array_like, shape (3,), optional
        Mean and initial velocity in m/s.
    y0 : array_like, shape (3,), optional
        Initial position in m.
    rng : numpy.random.Generator or int or None, optional
        Random generator or seed.

    Returns
    -------
    p : ndarray, shape (K, 3)
        Positions in m.
    """
    return gauss_markov_kinematics(n_steps, T, alpha, sigma_beta, vbar, y0, rng)[0]
