"""Tests of plant.trajectories: the UE2 cars, UE3 drone and UE4 Gauss-Markov sources.

``plant/data/tii_sample.csv`` is a synthetic 2 s flight at 500 Hz in the TII
drone-racing-dataset format: the first 2 s of ``drone_kinematics(t, center=(0, 0, 2))``
with x and y swapped back into the dataset's frame (positions rounded to 1e-6 m), plus
filler columns (timestamp, img_filename, accel_*, drone_roll/pitch/yaw).
"""

import csv
from pathlib import Path

import numpy as np
import pytest

from ris_predictive_control.plant import trajectories as tr

T = tr.DEFAULT_STEP_S
TII_SAMPLE = Path(tr.__file__).parent / "data" / "tii_sample.csv"
TII_SAMPLE_CENTER_M = (0.0, 0.0, 2.0)
TII_SAMPLE_RATE_HZ = 500
CSV_ROUNDING_M = 1e-6


# --------------------------------------------------------------------------- cars
@pytest.fixture(scope="module")
def car_runs():
    t = np.arange(int(round(14.0 / T)) + 1) * T
    runs = {}
    for name in ("diesel", "electric"):
        params = tr.load_car_parameters(name)
        a, v = tr.car_kinematics(t, params)
        runs[name] = (params, a, v)
    return t, runs


@pytest.mark.parametrize("name, expected_s", [("electric", 11.1), ("diesel", 10.1)])
def test_car_zero_to_100(car_runs, name, expected_s):
    t, runs = car_runs
    _, _, v = runs[name]
    assert tr.time_to_speed(t, v) == pytest.approx(expected_s, abs=0.3)


def test_electric_leads_early(car_runs):
    t, runs = car_runs
    for time_s in (1.0, 2.0, 3.0):
        k = int(round(time_s / T))
        assert runs["electric"][2][k] > runs["diesel"][2][k]
    k = int(round(2.0 / T))
    assert runs["electric"][2][k] > 2.0 * runs["diesel"][2][k]


def test_speed_is_the_ue_block_integral_of_acceleration(car_runs):
    _, runs = car_runs
    for _, a, v in runs.values():
        assert v[0] == 0.0
        np.testing.assert_array_equal(v[1:], v[:-1] + T * a[:-1])  # bit-identical
        assert np.all(v >= 0.0)


def test_speed_matches_the_ue_motion_block(car_runs):
    from ris_predictive_control.plant import motion
    _, runs = car_runs
    for _, a, v in runs.values():
        u = np.zeros((a.size, 3))
        u[:, 1] = -a  # UE2 drives along -y
        _, v_ue = motion.integrate_motion(np.zeros(6), u, T)
        np.testing.assert_array_equal(-v_ue[:, 1], v)


def test_diesel_shift_gaps_only_resist(car_runs):
    t, runs = car_runs
    params, a, v = runs["diesel"]
    mass = params["mass_kg"]
    resistance = (params["rolling_resistance_coefficient"] * tr.GRAVITY_MPS2
                  + params["air_density_kgpm3"] * params["drag_area_m2"] * v**2 / (2 * mass))
    gap = params["shift_gap_s"]
    in_gap = np.zeros(t.size, dtype=bool)
    for shift in params["shift_times_s"]:
        in_gap |= (t >= shift) & (t < shift + gap)
    assert in_gap.sum() >= len(params["shift_times_s"]) * int(gap / T) - 2
    np.testing.assert_allclose(a[in_gap], -resistance[in_gap], rtol=1e-12)
    assert np.all(a[in_gap] < 0.0)
    # The drive is back right after each gap.
    for shift in params["shift_times_s"]:
        k_after = int(np.ceil((shift + gap) / T)) + 1
        assert a[k_after] > 1.0


def test_car_at_rest_does_not_roll_back():
    params = tr.load_car_parameters("diesel")
    params["launch_coefficient_mps4"] = 1e-6  # drive stays below rolling resistance
    t = np.arange(2001) * T
    a, v = tr.car_kinematics(t, params)
    assert np.all(v == 0.0)
    assert np.all(a == 0.0)


def test_car_stops_without_reversing():
    params = tr.load_car_parameters("electric")
    params["shift_times_s"] = [3.0]
    params["shift_gap_s"] = 1000.0  # coast to rest after 3 s
    t = np.arange(int(round(100.0 / T)) + 1) * T
    a, v = tr.car_kinematics(t, params)
    assert np.all(v >= 0.0)
    assert v[-1] == 0.0
    assert a[-1] == 0.0
    assert tr.car_speed(t, params)[-1] == 0.0
    np.testing.assert_array_equal(tr.car_acceleration(t, params), a)


def test_cars_json_entries_have_descriptions():
    import json

    with open(tr.CARS_JSON_PATH, encoding="utf-8") as handle:
        cars = json.load(handle)
    assert set(cars) == {"diesel", "electric"}
    for name in cars:
        params = tr.load_car_parameters(name)
        assert isinstance(params["description"], str) and params["description"].strip()
        assert "\n" not in params["description"]
        assert set(tr.CAR_PARAMETER_KEYS) <= set(params)


def test_car_parameter_errors(tmp_path):
    with pytest.raises(ValueError, match="no car named 'petrol'"):
        tr.load_car_parameters("petrol")
    bad = tmp_path / "cars.json"
    bad.write_text('{"x": {"description": "d", "mass_kg": 1000}}')
    with pytest.raises(ValueError, match="lacks the keys"):
        tr.load_car_parameters("x", bad)
    bad.write_text("{not json")
    with pytest.raises(ValueError, match="not valid JSON"):
        tr.load_car_parameters("x", bad)
    params = tr.load_car_parameters("diesel")
    params["mass_kg"] = -1.0
    with pytest.raises(ValueError, match="mass_kg"):
        tr.car_acceleration(np.arange(10) * T, params)


@pytest.mark.parametrize("t, match", [
    (np.arange(1, 10) * T, "start at 0"),
    (np.array([0.0, 0.001, 0.003]), "uniform"),
    (np.array([0.0]), "at least two"),
    (np.zeros((3, 2)), "1-D"),
    (np.array([0.0, np.nan]), "NaN"),
])
def test_car_time_grid_errors(t, match):
    with pytest.raises(ValueError, match=match):
        tr.car_acceleration(t, tr.load_car_parameters("electric"))


# --------------------------------------------------------------- acceleration CSV
def write_profile(path, rows, header="time_s,accel_mps2", comment="# measured profile"):
    lines = [comment, header] + [f"{time},{accel}" for time, accel in rows]
    path.write_text("\n".join(lines) + "\n")
    return path


def test_acceleration_csv_round_trip(tmp_path):
    t = np.arange(1001) * 0.01
    a = 3.0 * np.sin(t)
    path = tmp_path / "a.csv"
    with open(path, "w", newline="") as handle:
        handle.write("# user profile\n")
        writer = csv.writer(handle)
        writer.writerow(tr.ACCEL_CSV_COLUMNS)
        writer.writerows(zip(t.tolist(), a.tolist()))
    np.testing.assert_array_equal(tr.load_acceleration_csv(path, t), a)


def test_acceleration_csv_interpolates(tmp_path):
    path = write_profile(tmp_path / "a.csv", [(0.0, 0.0), (1.0, 2.0), (3.0, -2.0)])
    result = tr.load_acceleration_csv(path, [0.0, 0.5, 1.0, 2.0, 2.5, 3.0])
    np.testing.assert_allclose(result, [0.0, 1.0, 2.0, 0.0, -1.0, -2.0], rtol=0, atol=1e-15)


def test_acceleration_csv_out_of_range(tmp_path):
    path = write_profile(tmp_path / "a.csv", [(0.0, 1.0), (5.0, 1.0)])
    with pytest.raises(ValueError, match=r"needs a\(t\) on \[0, 6\] s but the file gives \[0, 5\] s"):
        tr.load_acceleration_csv(path, np.linspace(0.0, 6.0, 7))
    with pytest.raises(ValueError, match="needs a"):
        tr.load_acceleration_csv(path, [-0.1, 1.0])


@pytest.mark.parametrize("header, rows, match", [
    ("time,accel", [(0, 1), (1, 1)], r"line 2: expected the header 'time_s,accel_mps2'"),
    ("time_s,accel_mps2", [(0, 1), (1, "fast")], "line 4: expected numbers"),
    ("time_s,accel_mps2", [(0, 1), (1, "1,2")], "line 4: expected 2 values"),
    ("time_s,accel_mps2", [(0, 1), (1, "nan")], "line 4: NaN"),
    ("time_s,accel_mps2", [(0, 1), (1, 1), (1, 2)], "line 5: time_s must increase"),
    ("time_s,accel_mps2", [(0, 1)], "at least 2 data rows"),
])
def test_acceleration_csv_malformed(tmp_path, header, rows, match):
    path = write_profile(tmp_path / "a.csv", rows, header=header)
    with pytest.raises(ValueError, match=match):
        tr.load_acceleration_csv(path, [0.0])


def test_acceleration_csv_without_header(tmp_path):
    path = tmp_path / "a.csv"
    path.write_text("# only comments\n\n")
    with pytest.raises(ValueError, match="no header"):
        tr.load_acceleration_csv(path, [0.0])


# --------------------------------------------------------------------------- drone
@pytest.fixture(scope="module")
def drone():
    t = np.arange(int(round(tr.DRONE_SPAN_S / T))) * T  # [0, span) without its end point
    return (t,) + tr.drone_kinematics(t)


def test_drone_peaks(drone):
    _, _, v, a = drone
    assert np.max(np.linalg.norm(v, axis=1)) > 21.0
    assert np.max(np.linalg.norm(a, axis=1)) > 52.0


def test_drone_centre_and_extent(drone):
    t, p, _, _ = drone
    np.testing.assert_allclose(p.mean(axis=0), tr.DRONE_CENTER_M, rtol=0, atol=1e-9)
    center = (35.0, -3.0, -10.0)
    np.testing.assert_allclose(tr.drone_positions(t, center).mean(axis=0), center, rtol=0, atol=1e-9)
    extent = np.ptp(p, axis=0)
    assert extent[1] > extent[0] and extent[1] > extent[2]


def test_drone_derivatives_match_finite_differences(drone):
    t, p, v, a = drone
    v_fd = (p[2:] - p[:-2]) / (2 * T)
    a_fd = (p[2:] - 2 * p[1:-1] + p[:-2]) / T**2
    np.testing.assert_allclose(v_fd, v[1:-1], rtol=0, atol=1e-4)
    np.testing.assert_allclose(a_fd, a[1:-1], rtol=0, atol=1e-2)
    # ... and the analytic acceleration is the derivative of the analytic velocity.
    np.testing.assert_allclose((v[2:] - v[:-2]) / (2 * T), a[1:-1], rtol=0, atol=1e-3)


def test_drone_span_errors():
    with pytest.raises(ValueError, match="defined on"):
        tr.drone_positions([0.0, tr.DRONE_SPAN_S + 0.01])
    with pytest.raises(ValueError, match="defined on"):
        tr.drone_positions([-0.01])
    with pytest.raises(ValueError, match="center"):
        tr.drone_positions([0.0], center=(1.0, 2.0))


# ----------------------------------------------------------------------- TII loader
@pytest.fixture(scope="module")
def tii_raw():
    with open(TII_SAMPLE, newline="") as handle:
        rows = list(csv.DictReader(handle))
    return {name: np.array([float(row[name]) for row in rows])
            for name in (tr.TII_TIME_COLUMN,) + tr.TII_POSITION_COLUMNS}


def test_tii_sample_is_small_and_500_hz(tii_raw):
    assert TII_SAMPLE.stat().st_size < 200_000
    np.testing.assert_allclose(np.diff(tii_raw["elapsed_time"]), 1.0 / TII_SAMPLE_RATE_HZ, atol=1e-9)


def test_tii_swap_rate_and_spline(tii_raw):
    t_start, t_end = 0.5, 1.5
    t, p = tr.load_tii_csv(TII_SAMPLE, t_start=t_start, t_end=t_end)
    assert p.shape == (1001, 3)
    np.testing.assert_allclose(t, np.arange(1001) * 1e-3, rtol=0, atol=1e-15)
    # Every other 1 kHz instant is a 500 Hz sample: the spline passes through it, x/y swapped.
    time = tii_raw["elapsed_time"]
    window = (time >= t_start - 1e-9) & (time <= t_end + 1e-9)
    assert window.sum() == 501
    np.testing.assert_allclose(p[::2, 0], tii_raw["drone_y"][window], rtol=0, atol=1e-9)
    np.testing.assert_allclose(p[::2, 1], tii_raw["drone_x"][window], rtol=0, atol=1e-9)
    np.testing.assert_allclose(p[::2, 2], tii_raw["drone_z"][window], rtol=0, atol=1e-9)
    # Between samples it follows the smooth flight the file was made from.
    truth = tr.drone_positions(t + t_start, center=TII_SAMPLE_CENTER_M)
    np.testing.assert_allclose(p, truth, rtol=0, atol=10 * CSV_ROUNDING_M)


def test_tii_other_step_and_centre():
    center = (20.0, 0.0, -10.0)
    t, p = tr.load_tii_csv(TII_SAMPLE, t_start=0.2, t_end=1.8, center=center, T=2e-3)
    assert t.size == 801
    assert t[-1] == pytest.approx(1.6)
    np.testing.assert_allclose(p.mean(axis=0), center, rtol=0, atol=1e-9)
    _, p_raw = tr.load_tii_csv(TII_SAMPLE, t_start=0.2, t_end=1.8, T=2e-3)
    offset = p - p_raw
    np.testing.assert_allclose(offset, np.broadcast_to(offset[0], offset.shape), atol=1e-12)


def test_tii_whole_file_window(tii_raw):
    t, p = tr.load_tii_csv(TII_SAMPLE, t_start=0.0, t_end=2.0)
    assert t.size == 2001
    np.testing.assert_allclose(p[-1, 0], tii_raw["drone_y"][-1], atol=1e-9)


def test_tii_errors(tmp_path):
    with pytest.raises(ValueError, match="outside the file"):
        tr.load_tii_csv(TII_SAMPLE)  # default 29-35 s is beyond the 2 s sample
    with pytest.raises(ValueError, match="t_end > t_start"):
        tr.load_tii_csv(TII_SAMPLE, t_start=1.0, t_end=0.5)
    with pytest.raises(ValueError, match="T must be a finite number > 0"):
        tr.load_tii_csv(TII_SAMPLE, t_start=0.0, t_end=1.0, T=0.0)

    lines = TII_SAMPLE.read_text().splitlines()
    header = lines[0].split(",")
    missing = tmp_path / "missing.csv"
    keep = [i for i, name in enumerate(header) if name != "drone_z"]
    missing.write_text("\n".join(",".join(line.split(",")[i] for i in keep) for line in lines[:50]))
    with pytest.raises(ValueError, match=r"missing the columns \['drone_z'\]"):
        tr.load_tii_csv(missing, t_start=0.0, t_end=0.05)

    x_col = header.index("drone_x")
    broken = lines[:50]
    fields = broken[10].split(",")
    fields[x_col] = "nan"
    broken[10] = ",".join(fields)
    nan_file = tmp_path / "nan.csv"
    nan_file.write_text("\n".join(broken))
    with pytest.raises(ValueError, match="line 11: NaN"):
        tr.load_tii_csv(nan_file, t_start=0.0, t_end=0.05)

    t_col = header.index("elapsed_time")
    fields = lines[20].split(",")
    fields[t_col] = lines[19].split(",")[t_col]
    repeated = tmp_path / "repeated.csv"
    repeated.write_text("\n".join(lines[:20] + [",".join(fields)] + lines[21:50]))
    with pytest.raises(ValueError, match="line 21: elapsed_time must increase"):
        tr.load_tii_csv(repeated, t_start=0.0, t_end=0.05)


# ------------------------------------------------------------------- Gauss-Markov
def velocities_from_positions(p, step):
    return np.diff(p, axis=0) / step


def test_gauss_markov_full_memory_is_constant_velocity():
    n = 5000
    vbar = np.array(tr.GM_MEAN_VELOCITY_MPS)
    y0 = np.array(tr.GM_INITIAL_POSITION_M)
    p, v = tr.gauss_markov_kinematics(n, T, alpha=1.0, sigma_beta=5.0, rng=1)
    np.testing.assert_array_equal(v, np.broadcast_to(vbar, (n, 3)))
    np.testing.assert_allclose(p, y0 + np.arange(n)[:, None] * T * vbar, rtol=0, atol=1e-9)


def test_gauss_markov_no_memory_is_white_noise_about_vbar():
    n, sigma = 200_000, 3.0
    vbar = np.array(tr.GM_MEAN_VELOCITY_MPS)
    p = tr.gauss_markov_positions(n, T, alpha=0.0, sigma_beta=sigma, rng=7)
    deviation = velocities_from_positions(p, T) - vbar  # v[k] - vbar, k >= 1
    expected = sigma * np.random.default_rng(7).standard_normal((n - 1, 3))
    np.testing.assert_allclose(deviation, expected, rtol=0, atol=1e-8)
    assert np.std(deviation, axis=0) == pytest.approx([sigma] * 3, rel=0.02)
    lag1 = np.mean(deviation[1:] * deviation[:-1], axis=0) / sigma**2
    assert np.all(np.abs(lag1) < 0.02)


def test_gauss_markov_stationary_std_needs_the_sqrt_factor():
    # Without sqrt(1 - alpha^2) the stationary std would be sigma / 0.8 = 1.25 sigma.
    n, sigma, alpha = 400_000, 2.0, 0.6
    _, v = tr.gauss_markov_kinematics(n, T, alpha, sigma, rng=3)
    deviation = v[1000:] - np.array(tr.GM_MEAN_VELOCITY_MPS)
    assert np.std(deviation, axis=0) == pytest.approx([sigma] * 3, rel=0.05)
    lag1 = np.mean(deviation[1:] * deviation[:-1], axis=0) / np.var(deviation, axis=0)
    assert lag1 == pytest.approx([alpha] * 3, abs=0.02)


def test_gauss_markov_recursion_by_hand():
    n, alpha, sigma = 50, 0.8, 1.5
    vbar = np.array([1.0, 2.0, 3.0])
    y0 = np.array([4.0, 5.0, 6.0])
    p = tr.gauss_markov_positions(n, 0.01, alpha, sigma, vbar=vbar, y0=y0, rng=11)
    beta = sigma * np.random.default_rng(11).standard_normal((n - 1, 3))
    v, y = vbar.copy(), y0.copy()
    expected = [y.copy()]
    for k in range(1, n):
        v = alpha * v + (1 - alpha) * vbar + np.sqrt(1 - alpha**2) * beta[k - 1]
        y = y + v * 0.01
        expected.append(y.copy())
    np.testing.assert_allclose(p, expected, rtol=0, atol=1e-12)


def test_gauss_markov_seed_and_start():
    a = tr.gauss_markov_positions(1000, T, 0.5, 4.0, rng=42)
    b = tr.gauss_markov_positions(1000, T, 0.5, 4.0, rng=np.random.default_rng(42))
    c = tr.gauss_markov_positions(1000, T, 0.5, 4.0, rng=43)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    np.testing.assert_array_equal(a[0], tr.GM_INITIAL_POSITION_M)
    assert a.shape == (1000, 3)
    np.testing.assert_array_equal(tr.gauss_markov_positions(1, T, 0.5, 4.0, rng=0),
                                  [tr.GM_INITIAL_POSITION_M])


@pytest.mark.parametrize("kwargs, match", [
    (dict(alpha=1.5), "alpha"),
    (dict(alpha=-0.1), "alpha"),
    (dict(sigma_beta=-1.0), "sigma_beta"),
    (dict(T=0.0), "T must be"),
    (dict(n_steps=0), "n_steps"),
    (dict(n_steps=2.5), "n_steps"),
    (dict(vbar=(1.0, 2.0)), "vbar"),
])
def test_gauss_markov_errors(kwargs, match):
    arguments = dict(n_steps=10, T=T, alpha=0.5, sigma_beta=1.0) | kwargs
    with pytest.raises(ValueError, match=match):
        tr.gauss_markov_positions(**arguments)
