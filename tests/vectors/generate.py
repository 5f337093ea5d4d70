"""Write the shared test vectors of the controller: fixes in; r_hat, T_A, valid, the warning
flag, a checksum of V and r_hat_std out, step by step, as the Python controller
(:class:`ris_predictive_control.controller.ris_controller.RISController`) computes them.

The same files are read by pytest (tests/fmu/test_fmu_vectors.py: the Python controller and
both FMUs must reproduce them, bit for bit for naive / OPS / OPA, r_hat and r_hat_std to 1e-9
for the Kalman modes) and by the C harness (fmu_src/tests/vectors.c), and ship inside the FMUs
as their reference output (``extra/``). Format (docs/fmu.md):

    # <description>
    # parameters: mode=<mode> T_M=<s> t_d_hat=<s> horizon=<s> outlier_gate=<m> sigma_n=<m>
    time,y1,y2,y3,y_time,r_hat1,r_hat2,r_hat3,T_A,valid,warning,V_crc32,r_hat_std1,...,3

one row per control step: set y, y_time (at every step), read the outputs at ``time``, then
doStep to the next row's time. Numbers are shortest round-trip decimals ("nan", "inf"
allowed in the inputs); V_crc32 is the CRC-32 (zlib) of the M*N = 30 x 30 voltages as IEEE 754
binary64 little-endian bytes. Regenerate after a deliberate change of the controller:

    python tests/vectors/generate.py
"""

import zlib
from pathlib import Path

import numpy as np

from ris_predictive_control.controller.kalman import KALMAN_MODES
from ris_predictive_control.controller.predictor import latest_fix
from ris_predictive_control.controller.ris_controller import RISController
from ris_predictive_control.cosim.realization import draw, realization_seeds
from ris_predictive_control.cosim.scenarios import load_scenario

HERE = Path(__file__).parent
T = 1e-3
COLUMNS = ("time", "y1", "y2", "y3", "y_time", "r_hat1", "r_hat2", "r_hat3", "T_A", "valid",
           "warning", "V_crc32", "r_hat_std1", "r_hat_std2", "r_hat_std3")
PARAMETERS = ("mode", "T_M", "t_d_hat", "horizon", "outlier_gate", "sigma_n")
TDMA_PARAMETERS = ("K", "slot", "switch_ahead")
OUTPUTS = COLUMNS[COLUMNS.index("r_hat1"):]
EXACT_MODES = ("naive", "ops", "opa")     # bit for bit; the Kalman modes to TOLERANCE
TOLERANCE = 1e-9                          # m, absolute and relative: r_hat and r_hat_std


def v_checksum(V):
    """CRC-32 of the voltages as little-endian binary64."""
    return zlib.crc32(np.asarray(V, dtype="<f8").tobytes())


def held(fix_t, fix_y, step_t):
    """The localizer's output at every step: the newest fix and its time stamp."""
    idx = latest_fix(fix_t, step_t)
    return fix_y[idx], fix_t[idx]


def scenario_fixes(steps, scenario="ue1", **overrides):
    """A scenario's (paper-fit, sigma_n = 0.1 m) fixes of realization 0, held at every step."""
    sc = load_scenario(scenario, profile="paper-fit", sigma_n=0.1, seed=7, **overrides)
    t, _, fix_t, fix_y = draw(sc, realization_seeds(sc.config)[0])
    y, y_time = held(fix_t, fix_y, t[:steps])
    return t[:steps], y, y_time


def tdma_fixes(steps, scenarios, ue=None, unfed=()):
    """Each UE's fixes from its scenario (UE k: scenarios[k - 1]) and the ``ue`` input at every
    step (default 0: the round-robin schedule); the UEs in ``unfed`` get y = nan from the
    start (rejected at each new time stamp: they never have a fix)."""
    fixes = [scenario_fixes(steps, name) for name in scenarios]
    t = fixes[0][0]
    y = np.stack([f[1] for f in fixes], axis=1)
    y_time = np.stack([f[2] for f in fixes], axis=1)
    for k in unfed:
        y[:, k - 1] = np.nan
    return t, np.zeros(steps, dtype=int) if ue is None else ue(t), y, y_time


def ue_script(t):
    """The ue input of a self-scheduling master: UE 2, UE 1, then 5 (not in 0..K: warned, the
    round-robin decides), 0 and UE 2 again."""
    return np.select([t < 0.05, t < 0.1, t < 0.15, t < 0.2], [2, 1, 5, 0], 2)


def track(t):
    """A UE1-like path: 20 m/s along x, 4 m/s^2 along y."""
    t = np.asarray(t, dtype=float)
    return np.stack([10.0 + 20.0 * t, 50.0 - 2.0 * t * t, np.full_like(t, -30.0)], axis=-1)


def scripted(steps, events):
    """Inputs from ``events`` [(first step, y, y_time)], each held until the next one."""
    t = np.arange(steps) * T
    y, y_time = np.empty((steps, 3)), np.empty(steps)
    for i, (k, yi, ti) in enumerate(events):
        stop = events[i + 1][0] if i + 1 < len(events) else steps
        y[k:stop], y_time[k:stop] = yi, ti
    return t, y, y_time


def bad_inputs(steps=1000):
    """Every screening rule, a capped look-ahead and the re-acquisition of a real jump."""
    p = lambda s: track(s)                               # noqa: E731
    jump = np.array([0.0, 8.0, 0.0])
    return scripted(steps, [
        (0, p(0.0), 0.0), (100, p(0.1), 0.1),
        (150, [np.nan, 0.0, 0.0], 0.15),                 # not finite
        (160, p(0.1), 0.1),                              # the newest fix again: valid
        (170, p(0.17), np.inf),                          # not finite (time)
        (180, p(0.1), 0.1), (200, p(0.2), 0.2),
        (210, p(0.15), 0.15),                            # backwards
        (220, p(0.2) + 1.0, 0.2),                        # same time stamp, another y
        (230, p(0.2), float(np.nextafter(0.2, 1.0))),    # one ulp after the newest
        (240, p(0.5), 0.5),                              # from the future
        (260, [2e6, 0.0, 0.0], 0.26),                    # out of range
        (300, p(0.3), 0.3),
        (400, p(0.4) + jump, 0.4),                       # outlier (8 m > 5 m), held
        (800, p(0.8) + jump, 0.8),                       # newest fix older than the horizon
        (900, p(0.9) + jump, 0.9)])


CASES = {
    # name: (description, parameters, inputs)
    "ue1-naive": ("UE1 paper-fit fixes, sigma_n = 0.1 m, naive",
                  dict(mode="naive", sigma_n=0.1), lambda: scenario_fixes(400)),
    "ue1-ops": ("UE1 paper-fit fixes, sigma_n = 0.1 m, OPS",
                dict(mode="ops", sigma_n=0.1), lambda: scenario_fixes(400)),
    "ue1-opa": ("UE1 paper-fit fixes, sigma_n = 0.1 m, OPA",
                dict(mode="opa", sigma_n=0.1), lambda: scenario_fixes(400)),
    "irregular-ops": ("UE1 with 20 ms jitter and 30 % dropouts (divided differences), OPS",
                      dict(mode="ops", sigma_n=0.1),
                      lambda: scenario_fixes(700, jitter=0.02, dropout=0.3)),
    "irregular-opa": ("UE1 with 20 ms jitter and 30 % dropouts (divided differences), OPA",
                      dict(mode="opa", sigma_n=0.1),
                      lambda: scenario_fixes(700, jitter=0.02, dropout=0.3)),
    **{f"ue1-{mode}": (f"UE1 paper-fit fixes, sigma_n = 0.1 m, {mode}",
                       dict(mode=mode, sigma_n=0.1), lambda: scenario_fixes(400))
       for mode in KALMAN_MODES},
    **{f"irregular-{mode}": (f"UE1 with 20 ms jitter and 30 % dropouts, {mode}",
                             dict(mode=mode, sigma_n=0.1),
                             lambda: scenario_fixes(700, jitter=0.02, dropout=0.3))
       for mode in ("imm", "adaptive")},
    **{f"bad-inputs-{mode}": (f"every fix-screening rule, a capped look-ahead, a real jump, "
                              f"{mode}", dict(mode=mode, horizon=0.35, outlier_gate=5.0,
                                              sigma_n=0.05), bad_inputs)
       for mode in ("kf-ca", "adaptive")},
    "bad-inputs-naive": ("every fix-screening rule, a capped look-ahead, a real jump, naive",
                         dict(mode="naive", horizon=0.35, outlier_gate=5.0), bad_inputs),
    "bad-inputs-ops": ("every fix-screening rule, a capped look-ahead, a real jump, OPS",
                       dict(mode="ops", horizon=0.35, outlier_gate=5.0), bad_inputs),
    "bad-inputs-opa": ("every fix-screening rule, a capped look-ahead, a real jump, OPA",
                       dict(mode="opa", horizon=0.35, outlier_gate=5.0), bad_inputs),
    "held-prediction": ("an accepted fix pair 0.1 us apart: the prediction leaves +/- 1e6 m "
                        "and the setting is held; then a normal fix", dict(
                            mode="ops", outlier_gate=0.0), lambda: scripted(12, [
                                (0, [0.0, 0.0, 0.0], 0.0), (1, [9e3, 0.0, 0.0], 1e-7),
                                (6, [9e3, 0.0, 0.0], 0.005)])),
    "degenerate": ("T_M = 1e-300: the divided differences overflow and the fix is rejected",
                   dict(mode="opa", T_M=1e-300, outlier_gate=0.0), lambda: scripted(8, [
                       (0, [0.0, 0.0, 0.0], 0.0), (1, [1e6, 0.0, 0.0], 1e-290),
                       (2, [0.0, 0.0, 0.0], 2e-290)])),
}
TDMA_SCENARIOS = ("ue1", "ue2-diesel", "ue3", "ue4")
TDMA_CASES = {
    # name: (description, parameters, inputs); K UEs, one scenario each (docs/fmu.md, TDMA)
    "tdma-opa": ("K = 3 UEs (UE1, UE2 diesel, UE3 fixes), 20 ms round-robin slots, the setting "
                 "prepared for the UE scheduled at t + t_d_hat, OPA",
                 dict(mode="opa", K=3, slot=0.02), lambda: tdma_fixes(400, TDMA_SCENARIOS[:3])),
    "tdma-naive-switch": ("K = 3 UEs, 20 ms slots, the naive switch (the setting follows the "
                          "current slot's UE), OPS", dict(mode="ops", K=3, slot=0.02,
                                                           switch_ahead=0),
                          lambda: tdma_fixes(400, TDMA_SCENARIOS[:3])),
    "tdma-ue-input": ("K = 2 UEs, the ue input of a self-scheduling master (one value out of "
                      "0..K), kf-cv", dict(mode="kf-cv", K=2, slot=0.013),
                      lambda: tdma_fixes(300, TDMA_SCENARIOS[:2], ue_script)),
    "tdma-unfed": ("K = 4 UEs, UE 3 never has a fix (the phase-0 setting in its slots), 7 ms "
                   "slots, adaptive", dict(mode="adaptive", K=4, slot=0.007),
                   lambda: tdma_fixes(300, TDMA_SCENARIOS, unfed=(3,))),
}
DEFAULTS = dict(T_M=0.1, t_d_hat=0.02, horizon=1.0, outlier_gate=1e4, sigma_n=0.0)
TDMA_DEFAULTS = dict(slot=0.01, switch_ahead=1)


def case_parameters(parameters):
    """A case's parameters with the FMU defaults filled in, in PARAMETERS order (then K, slot
    and switch_ahead for a TDMA case)."""
    full = {**DEFAULTS, **TDMA_DEFAULTS, **parameters}
    names = PARAMETERS + (TDMA_PARAMETERS if "K" in parameters else ())
    return {name: full[name] for name in names}


def columns(K=None):
    """The header of a case: COLUMNS, or for a TDMA case of K UEs tdma_columns(K)."""
    if K is None:
        return COLUMNS
    return (("time", "ue") + tuple(f"y{k}_{i}" for k in range(1, K + 1) for i in (1, 2, 3))
            + tuple(f"y_time_{k}" for k in range(1, K + 1)) + ("ue_served",) + OUTPUTS)


def _controller(p):
    tdma = dict(K=int(p["K"]), slot=p["slot"], switch_ahead=bool(p["switch_ahead"])) \
        if "K" in p else {}
    return RISController(p["mode"], p["T_M"], p["t_d_hat"], horizon=p["horizon"],
                         outlier_gate=p["outlier_gate"], sigma_n=p["sigma_n"], **tdma)


def _outputs(c):
    return (*map(float, c.r_hat), float(c.T_A), int(c.valid), int(c.warning is not None),
            v_checksum(c.V), *map(float, c.r_hat_std))


def run_case(parameters, t, y, y_time):
    """The rows of a case as the Python controller computes them (tuples, COLUMNS order)."""
    c = _controller(case_parameters(parameters))
    rows = []
    for k in range(len(t)):
        c.step(t[k], y[k], y_time[k])
        rows.append((float(t[k]), *map(float, y[k]), float(y_time[k]), *_outputs(c)))
    return rows


def run_tdma_case(parameters, t, ue, y, y_time):
    """The rows of a TDMA case (tuples, columns(K) order): y (steps, K, 3), y_time (steps, K)."""
    c = _controller(case_parameters(parameters))
    rows = []
    for k in range(len(t)):
        c.step(t[k], y[k], y_time[k], ue=int(ue[k]))
        rows.append((float(t[k]), int(ue[k]), *map(float, y[k].ravel()),
                     *map(float, y_time[k]), c.ue_served, *_outputs(c)))
    return rows


def case_text(name):
    """The file content of one case (of CASES or TDMA_CASES)."""
    tdma = name in TDMA_CASES
    description, parameters, inputs = (TDMA_CASES if tdma else CASES)[name]
    p = case_parameters(parameters)
    lines = [f"# {name}: {description}",
             "# parameters: " + " ".join(f"{k}={v!r}" if k != "mode" else f"{k}={v}"
                                         for k, v in p.items()),
             ",".join(columns(p.get("K")))]
    rows = (run_tdma_case if tdma else run_case)(parameters, *inputs())
    lines += [",".join(repr(x) for x in row) for row in rows]
    return "\n".join(lines) + "\n"


def read_case(path):
    """A vector file -> (parameters dict, rows: ndarray (steps, len(columns)) of float); the
    columns are ``columns(params.get("K"))``."""
    lines = Path(path).read_text().splitlines()
    params = dict(item.split("=", 1) for item in lines[1].split(":", 1)[1].split())
    params = {k: v if k == "mode" else float(v) for k, v in params.items()}
    if "K" in params:
        params["K"] = int(params["K"])
    header = ",".join(columns(params.get("K")))
    if lines[2] != header:
        raise ValueError(f"{path}: expected the header {header}")
    rows = np.array([[float(x) for x in line.split(",")] for line in lines[3:]])
    return params, rows


def differing_rows(got, expected, mode, K=None):
    """Indices of the rows whose outputs differ beyond what the mode allows: naive / OPS / OPA
    every output bit for bit; the Kalman modes r_hat and r_hat_std to TOLERANCE (absolute and
    relative), T_A, valid, warning (and ue_served) exactly, and V_crc32 not at all (a cell whose
    phase lies on a LUT bin edge may take the other bin; tests/fmu/test_fmu_kalman.py checks V).
    K: that of a TDMA case (its columns)."""
    names = columns(K)
    col = {name: i for i, name in enumerate(names)}
    first = col["ue_served" if K is not None else "r_hat1"]
    outputs = list(range(first, len(names)))
    if mode in EXACT_MODES:
        return np.flatnonzero(np.any(got[:, outputs] != expected[:, outputs], axis=1))
    close = [col[c] for c in ("r_hat1", "r_hat2", "r_hat3", "r_hat_std1", "r_hat_std2",
                              "r_hat_std3")]
    exact = [col[c] for c in ("T_A", "valid", "warning") + (("ue_served",) if K else ())]
    far = ~np.isclose(got[:, close], expected[:, close], rtol=TOLERANCE, atol=TOLERANCE)
    return np.flatnonzero(np.any(far, axis=1)
                          | np.any(got[:, exact] != expected[:, exact], axis=1))


def case_files():
    """The single-UE vector files (CASES), sorted."""
    return sorted(p for p in HERE.glob("*.csv") if p.stem in CASES)


def tdma_case_files():
    """The TDMA vector files (TDMA_CASES), sorted."""
    return sorted(HERE.glob("tdma-*.csv"))


if __name__ == "__main__":
    for name in [*CASES, *TDMA_CASES]:
        path = HERE / f"{name}.csv"
        path.write_text(case_text(name))
        print(f"wrote {path}")
