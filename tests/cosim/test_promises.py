"""Promises of docs/studies.md about resuming a sweep: a stored point is reused only when its key
matches - the point's parameters, the modes, the engine, its seed and a fingerprint of the
Kalman defaults (cosim/sweep/study.py, point_key) - so a rerun that changes any of them
recomputes instead of reusing results made under other settings."""

import dataclasses

import pytest

from ris_predictive_control.controller.kalman import KalmanOptions
from ris_predictive_control.cosim.run import RunWarning
from ris_predictive_control.cosim.sweep import study as study_module
from ris_predictive_control.cosim.sweep.execute import run_sweep
from ris_predictive_control.cosim.sweep.store import read_records
from ris_predictive_control.cosim.sweep.study import point_key, study_from_data

SMALL = {
    "name": "small",
    "description": "two short UE1 points for the resume tests",
    "scenario": "ue1",
    "modes": ["naive", "ops"],
    "parameters": {"profile": "paper-fit", "duration": 0.25, "M": 4, "N": 4,
                   "realizations": 1},
    "axes": {"sigma_n": [0.1, 0.4]},
    "seed": 8,
    "plot": {"kind": "lines", "x": "sigma_n"},
}
PARAMS = {"profile": "paper-fit", "sigma_n": 0.1}


def sweep(out, engine="reference", force=False, **change):
    return run_sweep(study_from_data({**SMALL, **change}), out, engine=engine, workers=1,
                     force=force)


def other_defaults(monkeypatch):
    """Make the Kalman defaults the keys see different (q_scale 2 instead of 1)."""
    changed = dataclasses.replace(KalmanOptions(), q_scale=2.0)
    monkeypatch.setattr(study_module, "KalmanOptions", lambda: changed)


def test_point_key_names_modes_engine_seed_and_kalman_defaults(monkeypatch):
    """Changing the modes, the engine, the seed or the Kalman defaults changes the key; the
    same inputs give the same key."""
    key = point_key(PARAMS, ["naive", "ops"], "reference", 3)
    assert point_key(dict(PARAMS), ("naive", "ops"), "reference", 3) == key
    others = [point_key(PARAMS, ["naive", "opa"], "reference", 3),
              point_key(PARAMS, ["naive", "ops", "kf-cv"], "reference", 3),
              point_key(PARAMS, ["naive", "ops"], "fmu", 3),
              point_key(PARAMS, ["naive", "ops"], "reference", 4),
              point_key({**PARAMS, "sigma_n": 0.2}, ["naive", "ops"], "reference", 3)]
    other_defaults(monkeypatch)
    others.append(point_key(PARAMS, ["naive", "ops"], "reference", 3))
    assert len(set(others + [key])) == len(others) + 1


def test_a_rerun_with_other_modes_recomputes_rather_than_reuses(tmp_path):
    """Rerunning a study into its folder reuses every point; with another mode list every point
    runs again (its records hold the new modes; the shared mode, run on the same realisations,
    gives the same losses), and the first mode list is still reusable afterwards."""
    first = sweep(tmp_path)
    assert (first.ran, first.skipped) == (2, 0)
    again = sweep(tmp_path)
    assert (again.ran, again.skipped) == (0, 2)
    other = sweep(tmp_path, modes=["naive", "opa"])
    assert (other.ran, other.skipped) == (2, 0)
    assert all(set(r["losses_db"]) == {"naive", "opa"} for r in other.records)
    for a, b in zip(first.records, other.records):
        assert a["seed"] == b["seed"] and a["losses_db"]["naive"] == b["losses_db"]["naive"]
    assert len(read_records(tmp_path / "points.jsonl")) == 4
    assert (sweep(tmp_path).ran, sweep(tmp_path).skipped) == (0, 2)


def test_a_rerun_on_another_engine_recomputes(tmp_path):
    """A full sweep's folder rerun on another engine (allowed with --force) runs every point
    on that engine instead of taking the other engine's points."""
    assert sweep(tmp_path).ran == 2
    with pytest.warns(RunWarning, match="--force"):
        batch = sweep(tmp_path, engine="batch", force=True)
    assert (batch.ran, batch.skipped) == (2, 0)
    assert [r["engine"] for r in batch.records] == ["batch", "batch"]


def test_a_rerun_after_the_kalman_defaults_changed_recomputes(tmp_path, monkeypatch):
    """Stored points made under other Kalman defaults are not reused."""
    assert sweep(tmp_path, modes=["kf-cv"]).ran == 2
    assert sweep(tmp_path, modes=["kf-cv"]).ran == 0
    other_defaults(monkeypatch)
    rerun = sweep(tmp_path, modes=["kf-cv"])
    assert (rerun.ran, rerun.skipped) == (2, 0)
