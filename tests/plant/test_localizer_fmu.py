"""The Localizer FMUs (FMI 2 and 3): live mode without noise against plant/localizer.py's
sample_fixes (lag 0 and 1 ms, periods on and off the step grid), with noise and dropouts against
the Python twin plant/noise.py (bit for bit, and independent of how often the FMU is evaluated),
dropout statistics, replay mode, bad inputs and parameters, the shared bad tables, FMU states,
two instances, and fmpy's and fmutool's checks. Skipped when the plant FMUs are not built
(failed with RIS_REQUIRE_FMUS=1)."""

import math

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from ris_predictive_control.physics.constants import MAX_COORDINATE
from ris_predictive_control.plant.localizer import sample_fixes
from ris_predictive_control.plant.noise import LIVE, REPLAY, localizer_fixes, noise_and_mask
from ris_predictive_control.plant.tables import read_table, write_table

from plant_fmus import (REPO, TABLE_VECTORS, TOL, VERSIONS, PlantInstance, T, assert_conformant,
                        extractor, instances)

UE1 = REPO / "plant" / "data" / "trajectory_ue1.csv"
VECTORS = TABLE_VECTORS


@pytest.fixture(scope="session")
def unzipped(tmp_path_factory):
    """version -> (path, folder, model description) of the extracted Localizer FMU."""
    return extractor(tmp_path_factory, "Localizer", "loc")


class Localizer(PlantInstance):
    """One Localizer instance driven through fmpy; log messages in ``messages``."""

    def __init__(self, unzipped, version, name="localizer", start_time=0.0, initialize=True,
                 **params):
        super().__init__(unzipped, version, "Localizer", name)
        if initialize:
            self.initialize(start_time, **params)

    def refs(self, name, n=1):
        if self.fmi3 or n == 1:
            return [self.vars[name]]
        return [self.vars[f"{name}[{i}]"] for i in range(1, n + 1)]

    def set(self, **params):
        for name, value in params.items():
            if name in ("mode", "seed"):
                if not self.fmi3:
                    self.fmu.setInteger(self.refs(name), [value])
                elif name == "mode":
                    self.fmu.setInt64(self.refs(name), [value])
                else:
                    self.fmu.setUInt64(self.refs(name), [value])
            elif name == "fix_file":
                self.fmu.setString(self.refs(name), [str(value)])
            else:
                self.set_real(name, [value])

    def set_real(self, name, values):
        (self.fmu.setFloat64 if self.fmi3 else self.fmu.setReal)(self.refs(name, len(values)),
                                                                 list(values))

    def outputs(self):
        """(y (3,), y_time) at the current time."""
        refs = self.refs("y", 3) + self.refs("y_time")
        values = self.fmu.getFloat64(refs, 4) if self.fmi3 else self.fmu.getReal(refs)
        return np.array(values[:3]), values[3]

    def step(self, t, h=T):
        self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)

    def run(self, times, p, reads=1):
        """Set p[k], read the outputs ``reads`` times, step: y (K, 3), y_time (K,)."""
        y, y_time = np.empty((len(times), 3)), np.empty(len(times))
        for k, t in enumerate(times):
            self.set_real("p", list(p[k]))
            for _ in range(reads):
                y[k], y_time[k] = self.outputs()
            self.step(t, times[k + 1] - t if k + 1 < len(times) else T)
        return y, y_time



@pytest.fixture
def localizer(unzipped):
    yield from instances(Localizer, unzipped)


def fixes_of(y, y_time):
    """The distinct fixes the outputs held, in order: (fix_t (Q,), fix_y (Q, 3))."""
    change = np.append(True, y_time[1:] != y_time[:-1])
    return y_time[change], y[change]


def held(fix_t, fix_y, times, delay=0):
    """What a sample-and-hold outputs at each step: the newest fix at or before the step
    ``delay`` steps earlier."""
    idx = np.searchsorted(fix_t, times[:len(times) - delay] + 1e-9, side="right") - 1
    idx = np.concatenate([np.zeros(delay, int), idx])
    return fix_y[idx], fix_t[idx]


def ue1(K=None):
    t, p = read_table(UE1)
    return (t, p) if K is None else (t[:K], p[:K])


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("T_M", [0.1, 0.0125, 0.0333])
def test_live_without_noise_takes_sample_fixes_fixes(localizer, version, T_M):
    t, p = ue1()
    y, y_time = localizer(version, T_M=T_M, T=T).run(np.arange(len(t)) * T, p)
    ref_t, ref_y = sample_fixes(t, p, T_M)
    fix_t, fix_y = fixes_of(y, y_time)
    np.testing.assert_array_equal(fix_t, ref_t)
    assert np.max(np.abs(fix_y - ref_y)) <= TOL
    np.testing.assert_array_equal(fix_y, ref_y)
    hold_y, hold_t = held(ref_t, ref_y, t)
    np.testing.assert_array_equal(y, hold_y)
    np.testing.assert_array_equal(y_time, hold_t)


@pytest.mark.parametrize("version", VERSIONS)
def test_lag_undoes_an_input_fed_one_step_late(localizer, version):
    t, p = ue1()
    late = np.vstack([p[:1], p[:-1]])            # the input at step k is p[k - 1]
    times = np.arange(len(t)) * 1e6 / 1e9        # libcosim's clock
    y, y_time = localizer(version, T_M=0.1, T=T, lag=T).run(times, late)
    ref_t, ref_y = sample_fixes(t, p, 0.1)
    fix_t, fix_y = fixes_of(y, y_time)
    np.testing.assert_array_equal(fix_t, ref_t)
    np.testing.assert_array_equal(fix_y, ref_y)
    hold_y, hold_t = held(ref_t, ref_y, t, delay=1)      # the same fixes, one step later
    np.testing.assert_array_equal(y, hold_y)
    np.testing.assert_array_equal(y_time, hold_t)


@pytest.mark.parametrize("version", VERSIONS)
def test_live_with_noise_and_dropout_equals_the_python_twin(localizer, version):
    t, p = ue1()
    params = dict(T_M=0.01, sigma_n=0.5, seed=123456789, dropout=0.3)
    loc = localizer(version, T=T, **params)
    y, y_time = loc.run(np.arange(len(t)) * T, p)
    twin_t, twin_y = localizer_fixes(t, p, params["T_M"], params["sigma_n"], params["seed"],
                                     params["dropout"])
    fix_t, fix_y = fixes_of(y, y_time)
    np.testing.assert_array_equal(fix_t, twin_t)
    np.testing.assert_array_equal(fix_y, twin_y)        # bit for bit
    assert 0.55 < len(fix_t) / 300 < 0.85               # ~70 % of 300 fixes kept
    assert loc.warnings() == []


@pytest.mark.parametrize("version", VERSIONS)
def test_fixes_do_not_depend_on_how_often_the_fmu_is_evaluated(localizer, version):
    t, p = ue1(600)
    times = np.arange(len(t)) * T
    params = dict(T_M=0.01, T=T, sigma_n=0.2, seed=42, dropout=0.25)
    once = localizer(version, **params).run(times, p, reads=1)
    thrice = localizer(version, **params).run(times, p, reads=3)
    np.testing.assert_array_equal(once[0], thrice[0])
    np.testing.assert_array_equal(once[1], thrice[1])
    # a constant input and double steps: each fix is evaluated at another time, and has the
    # same value (its noise depends on seed and q only)
    still = np.tile([1.0, 2.0, 3.0], (len(t), 1))
    fine = fixes_of(*localizer(version, **params).run(times, still))
    coarse = fixes_of(*localizer(version, **params).run(times[::2], still[::2]))
    common, i, j = np.intersect1d(fine[0], coarse[0], return_indices=True)
    assert len(common) > 0.8 * len(coarse[0])
    np.testing.assert_array_equal(fine[1][i], coarse[1][j])
    # an input set again (a master's second pass) before the step replaces the first
    loc = localizer(version, **params)
    loc.set_real("p", [9.0, 9.0, 9.0])
    loc.outputs()
    loc.set_real("p", [1.0, 2.0, 3.0])
    y0, _ = loc.outputs()
    assert y0.tolist() == fine[1][0].tolist()


@pytest.mark.parametrize("version", VERSIONS)
def test_dropout_statistics(localizer, version):
    n_steps, dropout, seed = 20001, 0.3, 5
    still = np.tile([1.0, 2.0, 3.0], (n_steps, 1))
    y, y_time = localizer(version, T_M=T, T=T, seed=seed, dropout=dropout).run(
        np.arange(n_steps) * T, still)
    fix_t, _ = fixes_of(y, y_time)
    kept_fraction = (len(fix_t) - 1) / (n_steps - 1)      # fix 0 is always kept
    se = math.sqrt(dropout * (1 - dropout) / (n_steps - 1))
    assert abs(kept_fraction - (1 - dropout)) <= 3 * se, (kept_fraction, se)
    _, kept = noise_and_mask(seed, n_steps, dropout)
    np.testing.assert_array_equal(np.round(fix_t / T).astype(int), np.flatnonzero(kept))


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("lag", [0.0, 0.002])
def test_replay_returns_the_table_s_fixes(localizer, tmp_path, version, lag):
    rng = np.random.default_rng(3)
    rows_t = np.concatenate([[-0.5, 0.0], np.cumsum(rng.uniform(0.004, 0.2, 20))])
    rows_y = rng.uniform(-100, 100, (len(rows_t), 3))
    path = tmp_path / "fixes.csv"
    write_table(path, rows_t, rows_y)
    times = np.arange(3000) * T
    garbage = np.full((len(times), 3), np.nan)              # replay ignores its input
    loc = localizer(version, mode=REPLAY, fix_file=path, lag=lag)
    y, y_time = loc.run(times, garbage)
    idx = np.searchsorted(rows_t, np.maximum(times - lag, 0.0) + 1e-9, side="right") - 1
    np.testing.assert_array_equal(y, rows_y[idx])
    np.testing.assert_array_equal(y_time, rows_t[idx])
    assert loc.warnings() == []


@pytest.mark.parametrize("version", VERSIONS)
def test_bad_input_keeps_the_previous_fix_and_warns(localizer, version):
    t, p = ue1(400)
    bad = p.copy()
    bad[100] = [np.nan, 0.0, 0.0]                          # at fix 1 (t = 0.1 s)
    bad[200] = [0.0, np.inf, 0.0]                          # at fix 2
    bad[300] = [0.0, 0.0, 2 * MAX_COORDINATE]              # at fix 3
    bad[150] = [np.nan, np.nan, np.nan]                    # between fixes: not read
    loc = localizer(version, T_M=0.1, T=T)
    y, y_time = loc.run(np.arange(len(t)) * T, bad)
    assert np.isfinite(y).all() and np.isfinite(y_time).all()
    np.testing.assert_array_equal(y, np.tile(p[0], (len(t), 1)))
    np.testing.assert_array_equal(y_time, np.zeros(len(t)))
    warnings = loc.warnings()
    assert len(warnings) == 3, warnings
    assert "fix 1 due at 0.10000000000000001 s not taken" in warnings[0]
    assert "p = (nan, 0, 0)" in warnings[0] and "the fix at 0 s" in warnings[0]
    assert "inf" in warnings[1] and "2000000" in warnings[2]


@pytest.mark.parametrize("version", VERSIONS)
def test_bad_input_at_the_start_holds_the_documented_start_values(localizer, version):
    loc = localizer(version, T_M=0.1, T=T, start_time=2.0)
    y, y_time = loc.run(2.0 + np.arange(150) * T, np.vstack([[[np.nan] * 3],
                                                            np.ones((149, 3))]))
    np.testing.assert_array_equal(y[:100], np.zeros((100, 3)))
    np.testing.assert_array_equal(y_time[:100], np.full(100, 2.0))
    assert "no fix yet" in loc.warnings()[0]
    np.testing.assert_array_equal(y[100:], np.ones((50, 3)))   # the next fix is taken
    assert y_time[100] == 2.0 + 100 * T


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("params, problem", [
    (dict(T_M=0.01, T=0.02), "must not be longer than T_M"),
    (dict(dropout=1.0), "dropout must be in [0, 1)"),
    (dict(mode=REPLAY), "resources/fixes.csv"),    # empty fix_file: the shipped FMU has none
])
def test_bad_parameters_fail_initialization(localizer, version, params, problem):
    loc = localizer(version, initialize=False)
    with pytest.raises(FMICallException):
        loc.initialize(**params)
    assert any(problem in e for e in loc.errors()), loc.errors()


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("name, value", [
    ("T_M", 0.0), ("T", -1e-3), ("sigma_n", -0.1), ("dropout", 1.5), ("lag", float("nan")),
    ("mode", 3), ("mode", 0),
])
def test_out_of_range_parameters_are_refused_when_set(localizer, version, name, value):
    loc = localizer(version, initialize=False)
    with pytest.raises(FMICallException):
        loc.set(**{name: value})
    assert any(name in e for e in loc.errors()), loc.errors()


def test_fmi2_seed_must_not_be_negative(localizer):
    loc = localizer(2, initialize=False)
    with pytest.raises(FMICallException):
        loc.set(seed=-1)
    assert any("seed must be >= 0" in e for e in loc.errors())


@pytest.mark.parametrize("version", VERSIONS)
def test_replay_table_starting_after_the_start_time_is_an_error(localizer, tmp_path, version):
    path = tmp_path / "late.csv"
    write_table(path, [0.5, 1.0], [[1, 2, 3], [4, 5, 6]])
    loc = localizer(version, initialize=False)
    with pytest.raises(FMICallException):
        loc.initialize(start_time=0.25, mode=REPLAY, fix_file=path)
    assert any("after the start time" in e for e in loc.errors()), loc.errors()
    ok = localizer(version, start_time=0.5, mode=REPLAY, fix_file=path)   # at the start: fine
    assert ok.outputs()[1] == 0.5


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("name", sorted(p.name for p in VECTORS.glob("*.csv")))
def test_bad_fix_tables_fail_with_the_python_reader_s_message(localizer, version, name):
    path = VECTORS / name
    with pytest.raises(ValueError) as python:
        read_table(path)
    loc = localizer(version, initialize=False)
    with pytest.raises(FMICallException):
        loc.initialize(mode=REPLAY, fix_file=path)
    prefix = "Cannot load the fix_file table: "
    assert [e for e in loc.errors() if e.startswith(prefix)] == [f"{prefix}{python.value}."]


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("mode", [LIVE, REPLAY])
def test_fmu_state_round_trip(localizer, tmp_path, version, mode):
    t, p = ue1(900)
    times = np.arange(len(t)) * T
    path = tmp_path / "fixes.csv"
    write_table(path, t[::37], p[::37] + 0.5)
    params = dict(mode=mode, T_M=0.02, T=T, sigma_n=0.3, seed=8, dropout=0.2, fix_file=path)
    whole = localizer(version, **params).run(times, p)
    loc = localizer(version, **params)
    loc.run(times[:400], p[:400])
    state = loc.fmu.getFMUState()
    blob = loc.fmu.serializeFMUState(state)
    tail = loc.run(times[400:], p[400:])
    np.testing.assert_array_equal(tail[0], whole[0][400:])
    loc.fmu.setFMUState(state)
    again = loc.run(times[400:], p[400:])
    np.testing.assert_array_equal(again[0], tail[0])
    np.testing.assert_array_equal(again[1], tail[1])
    loc.fmu.freeFMUState(state)
    path.unlink()                                   # the state holds the replay table
    other = localizer(version, T_M=0.1, T=T, seed=99)
    restored = other.fmu.deserializeFMUState(blob)
    other.fmu.setFMUState(restored)
    other.fmu.freeFMUState(restored)
    moved = other.run(times[400:], p[400:])
    np.testing.assert_array_equal(moved[0], tail[0])
    np.testing.assert_array_equal(moved[1], tail[1])
    with pytest.raises(FMICallException):
        other.fmu.deserializeFMUState(blob[:-3])


@pytest.mark.parametrize("version", VERSIONS)
def test_two_instances_are_independent(localizer, version):
    t, p = ue1(500)
    a = localizer(version, name="a", T_M=0.01, T=T, sigma_n=0.1, seed=1)
    b = localizer(version, name="b", T_M=0.005, T=T, sigma_n=0.2, seed=2, dropout=0.5)
    ya, yb = np.empty((len(t), 3)), np.empty((len(t), 3))
    ta, tb = np.empty(len(t)), np.empty(len(t))
    for k in range(len(t)):
        for loc in (a, b):
            loc.set_real("p", list(p[k]))
        ya[k], ta[k] = a.outputs()
        yb[k], tb[k] = b.outputs()
        for loc in (a, b):
            loc.step(k * T)
    for (y, y_time), args in (((ya, ta), (0.01, 0.1, 1, 0.0)), ((yb, tb), (0.005, 0.2, 2, 0.5))):
        twin_t, twin_y = localizer_fixes(t, p, *args)
        fix_t, fix_y = fixes_of(y, y_time)
        np.testing.assert_array_equal(fix_t, twin_t)
        np.testing.assert_array_equal(fix_y, twin_y)


@pytest.mark.parametrize("version", VERSIONS)
def test_fmpy_validate_and_fmutool_check(unzipped, version):
    assert_conformant(unzipped(version)[0], version)
