"""Studies and sweeps (cosim/sweep): study files, determinism, resume, workers, Dask, report."""

import json

import numpy as np
import pytest

from ris_predictive_control.cosim.cli import main
from ris_predictive_control.cosim.run import RunWarning
from ris_predictive_control.cosim.sweep.execute import run_sweep
from ris_predictive_control.cosim.sweep.store import read_records
from ris_predictive_control.cosim.sweep.study import (available_studies, load_study, point_seed,
                                                      resolve_point, study_from_data)

TINY = {
    "name": "tiny",
    "description": "a small UE1 noise sweep for the tests",
    "scenario": "ue1",
    "modes": ["naive", "ops", "kf-cv", "adaptive"],
    "parameters": {"profile": "paper-fit", "duration": 0.3, "M": 6, "N": 6, "realizations": 2},
    "axes": {"sigma_n": [0.0, 0.3, 1.0], "t_d": [0.0, 0.02]},
    "seed": 5,
    "plot": {"kind": "lines", "x": "sigma_n", "panels": ["t_d"]},
}


def losses(result):
    return [r["losses_db"] for r in result.records]


@pytest.fixture(scope="module")
def tiny_reference(tmp_path_factory):
    return run_sweep(study_from_data(TINY), tmp_path_factory.mktemp("ref"), workers=1)


def test_shipped_studies_load_in_full_and_quick_form():
    names = available_studies()
    for name in ("noise", "tm", "td", "tdhat", "cars", "drone", "gauss-markov", "goal",
                 "q-sensitivity"):
        assert name in names
    noise = load_study("noise")
    assert len(noise.axes["sigma_n"]) == 13 and noise.parameters["realizations"] == 100
    assert noise.axes["sigma_n"][0] == 0.01 and noise.axes["sigma_n"][-1] == 100.0
    assert load_study("drone").axes["x"] == [5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0]
    for name in names:
        full, quick = load_study(name), load_study(name, quick=True)
        assert 1 <= len(quick.points()) <= min(4, len(full.points()))


def test_drone_and_gauss_markov_points_reach_the_trajectory():
    from ris_predictive_control.cosim.scenarios import load_scenario
    drone = load_study("drone")
    name, kwargs, _ = resolve_point(drone, {**drone.parameters, "profile": "paper-fit",
                                                   "sigma_n": 0.1, "x": 35.0})
    assert load_scenario(name, **kwargs).trajectory["center"] == [35.0, 0.0, -10.0]
    gm = load_study("gauss-markov")
    name, kwargs, _ = resolve_point(gm, {**gm.parameters, "profile": "paper-fit",
                                                "alpha": 0.6, "sigma_beta": 3.0})
    sc = load_scenario(name, **kwargs)
    assert (sc.trajectory["alpha"], sc.trajectory["sigma_beta"]) == (0.6, 3.0)
    q = load_study("q-sensitivity")
    _, _, kalman = resolve_point(q, q.points()[0])
    assert kalman == {"q_scale": 0.001}


@pytest.mark.parametrize("change, message", [
    ({"colour": "red"}, "unknown key"),
    ({"axes": {"sigma": [0.1]}}, "unknown run parameter"),
    ({"axes": {"sigma_n": {"logspace": [0, 1]}}}, "logspace"),
    ({"axes": {"sigma_n": 0.1}}, "must be a list"),
    ({"axes": {"seed": [1, 2]}}, "seed"),
    ({"modes": ["ops", "kalman"]}, "unknown mode"),
    ({"axes": {"kalman.q": [1.0]}}, "unknown Kalman option"),
    ({"trajectory": {"center": ["$x", 0, -10]}}, "$x"),
    ({"plot": {"kind": "pie"}}, "plot kind"),
    ({"scenario": "ue9"}, "unknown scenario"),
])
def test_bad_study_files_are_rejected(change, message):
    with pytest.raises(ValueError, match=message.replace("$", r"\$")):
        study_from_data({**TINY, **change})


def test_unknown_study_name():
    with pytest.raises(ValueError, match="unknown study"):
        load_study("noise2")


def test_sweep_writes_results_and_is_deterministic(tiny_reference, tmp_path):
    res = tiny_reference
    assert res.ran == 6 and res.skipped == 0
    assert [r["params"]["sigma_n"] for r in res.records] == [0.0, 0.0, 0.3, 0.3, 1.0, 1.0]
    header = res.files["csv"].read_text().splitlines()[0].split(",")
    assert header[:4] == ["sigma_n", "t_d", "seed", "realizations"] and "adaptive:whole" in header
    assert len(res.files["csv"].read_text().splitlines()) == 7
    data = json.loads(res.files["json"].read_text())
    assert data["study"]["name"] == "tiny" and len(data["points"]) == 6
    assert res.files["plot"].read_bytes()[:4] == b"\x89PNG"
    assert not [p for p in res.out_dir.iterdir() if p.name.startswith(".")]
    again = run_sweep(study_from_data(TINY), res.out_dir, workers=1)
    assert again.ran == 0 and again.skipped == 6 and losses(again) == losses(res)
    # the seed of a point depends on its parameters only, not on its place in the grid
    reordered = {**TINY, "axes": {"t_d": [0.02, 0.0], "sigma_n": [1.0, 0.3, 0.0]}}
    other = run_sweep(study_from_data(reordered), tmp_path, workers=1)
    by_params = {json.dumps(r["params"], sort_keys=True): r for r in other.records}
    for r in res.records:
        twin = by_params[json.dumps(r["params"], sort_keys=True)]
        assert twin["seed"] == r["seed"] == point_seed(5, r["params"])
        assert twin["losses_db"] == r["losses_db"]


def test_interrupted_sweep_resumes_to_identical_results(tiny_reference, tmp_path):
    class Stop(Exception):
        pass

    def stop_after_two(record, done, total):
        if done == 2:
            raise Stop

    with pytest.raises(Stop):
        run_sweep(study_from_data(TINY), tmp_path, workers=1, on_point=stop_after_two)
    assert len(read_records(tmp_path / "points.jsonl")) == 2
    with open(tmp_path / "points.jsonl", "a") as f:      # a writer killed mid-line
        f.write('{"key": "half a reco')
    with pytest.warns(RunWarning, match="line 3: removed an incomplete last line"):
        resumed = run_sweep(study_from_data(TINY), tmp_path, workers=1)
    assert resumed.ran == 4 and resumed.skipped == 2
    assert losses(resumed) == losses(tiny_reference)
    lines = (tmp_path / "points.jsonl").read_text().splitlines()
    assert len(lines) == 6 and len(read_records(tmp_path / "points.jsonl")) == 6   # repaired


def test_worker_processes_give_identical_results(tiny_reference, tmp_path):
    res = run_sweep(study_from_data(TINY), tmp_path, workers=2)
    assert losses(res) == losses(tiny_reference)


def test_dask_cluster_gives_identical_results(tiny_reference, tmp_path):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        res = run_sweep(study_from_data(TINY), tmp_path, scheduler=cluster.scheduler_address)
    assert losses(res) == losses(tiny_reference)


def test_kalman_options_reach_the_workers_with_common_seeds(tmp_path):
    study = study_from_data({**TINY, "modes": ["ops", "kf-cv"], "common_seed": ["kalman.q_scale"],
                             "axes": {"kalman.q_scale": [0.01, 100.0]},
                             "parameters": {**TINY["parameters"], "sigma_n": 0.5}})
    a, b = run_sweep(study, tmp_path, workers=2).records
    assert a["seed"] == b["seed"] and a["losses_db"]["ops"] == b["losses_db"]["ops"]
    assert a["losses_db"]["kf-cv"] != b["losses_db"]["kf-cv"]


def test_batch_engine_matches_reference(tmp_path):
    for axes in ({"sigma_n": [0.3]}, {"sigma_n": [0.3], "kalman.q_scale": [10.0]}):
        study = study_from_data({**TINY, "axes": axes})
        ref = run_sweep(study, tmp_path / "ref", workers=1).records[0]
        fast = run_sweep(study, tmp_path / "batch", engine="batch", workers=1).records[0]
        assert set(fast["engines"].values()) == {"batch"}       # Kalman options included
        for m in study.modes:
            assert fast["losses_db"][m]["whole"] == pytest.approx(ref["losses_db"][m]["whole"],
                                                                  abs=1e-9)


def test_series_are_recorded(tmp_path):
    study = study_from_data({**TINY, "series": {"every": 0.05}, "axes": {"sigma_n": [0.1]},
                             "plot": {"kind": "series"}})
    rec = run_sweep(study, tmp_path, workers=1).records[0]
    assert len(rec["series"]["t"]) == 6 and rec["series"]["t"][0] == pytest.approx(0.025)
    K = np.mean(rec["series"]["ops"])
    assert K == pytest.approx(rec["losses_db"]["ops"]["whole"], rel=1e-9)


def test_fmu_engine_runs_every_mode_through_the_fmu(tmp_path):
    """A study's kalman.* options reach the FMU's parameters: a point with q_scale = 30 equals
    the reference engine's point with it."""
    study = study_from_data({**TINY, "axes": {"sigma_n": [0.3], "kalman.q_scale": [30.0]}})
    rec = run_sweep(study, tmp_path / "fmu", engine="fmu", workers=1).records[0]
    ref = run_sweep(study, tmp_path / "ref", workers=1).records[0]
    assert rec["engines"] == {"naive": "fmu", "ops": "fmu", "kf-cv": "fmu", "adaptive": "fmu"}
    for m in study.modes:
        for w, value in ref["losses_db"][m].items():
            assert rec["losses_db"][m][w] == pytest.approx(value, abs=1e-9)


def test_cli_sweep_on_the_fmu_engine_equals_the_reference_engine(tmp_path, capsys):
    """`ris-cosim sweep STUDY --engine fmu` (the real controller FMU, in two worker processes):
    every point record says engine fmu and every mode ran in the FMU, and the losses - per
    window and per realisation - equal the reference engine's to 1e-9 dB. With the varactor
    reflection the power depends on the FMU's V as well as its r_hat."""
    study_file = tmp_path / "tiny.json"
    study_file.write_text(json.dumps({**TINY, "axes": {"sigma_n": [0.1, 0.5]},
                                      "parameters": {**TINY["parameters"],
                                                     "reflection": "varactor"}}))
    records = {}
    for engine, workers in (("fmu", "2"), ("reference", "1")):
        out = tmp_path / engine
        assert main(["sweep", str(study_file), "--engine", engine, "--out", str(out),
                     "--workers", workers, "--no-progress"]) == 0
        assert "2 points (2 run, 0 reused)" in capsys.readouterr().out
        records[engine] = {r["params"]["sigma_n"]: r
                           for r in read_records(out / "points.jsonl").values()}
        data = json.loads((out / "results.json").read_text())
        assert [p["engine"] for p in data["points"]] == [engine, engine]
    assert sorted(records["fmu"]) == sorted(records["reference"]) == [0.1, 0.5]
    for sigma_n, fmu in records["fmu"].items():
        ref = records["reference"][sigma_n]
        assert fmu["engine"] == "fmu" and ref["engine"] == "reference"
        assert fmu["engines"] == dict.fromkeys(TINY["modes"], "fmu")
        assert (fmu["params"], fmu["seed"]) == (ref["params"], ref["seed"])
        for m in TINY["modes"]:
            assert ref["losses_db"][m]
            for w, value in ref["losses_db"][m].items():
                assert fmu["losses_db"][m][w] == pytest.approx(value, abs=1e-9), (sigma_n, m, w)
                np.testing.assert_allclose(fmu["per_realization"][m][w],
                                           ref["per_realization"][m][w], rtol=0, atol=1e-9)


def test_cli_sweep_and_report(tmp_path, capsys):
    study_file = tmp_path / "tiny.json"
    study_file.write_text(json.dumps({**TINY, "axes": {"sigma_n": [0.1, 0.5]}}))
    assert main(["sweep", str(study_file), "--out", str(tmp_path / "out"), "--workers", "1",
                 "--no-progress"]) == 0
    printed = capsys.readouterr().out
    assert "2 points (2 run, 0 reused)" in printed and "results.csv" in printed
    for argv in (["sweep", "nosuchstudy"],
                 ["report", "--studies", "noise,nosuchstudy", "--out", str(tmp_path / "r")]):
        assert main(argv) == 2
        assert "unknown study" in capsys.readouterr().err
    assert main(["sweep", str(study_file), "--workers", "0"]) == 2
    assert "--workers must be an integer >= 1" in capsys.readouterr().err
    assert main(["sweep", "list"]) == 0
    assert "gauss-markov" in capsys.readouterr().out


def test_quick_report(tmp_path):
    """The whole report pipeline on the studies' quick variants (about 20 s)."""
    from ris_predictive_control.cosim.results_report import run_report
    md = run_report(tmp_path / "results", quick=True, workers=2)
    assert md == tmp_path / "results.md"
    text = md.read_text()
    for heading in ("Fig. Pr", "Fig. PLs", "Fig. SR(a)", "Fig. SR(b)", "Fig. SR(c)",
                    "Fig. golf(a)", "Table golf", "Fig. drone(a)/(b)", "Fig. drone(c)", "Fig. gm",
                    "The factor-2 gap", "The same point in two studies", "the goal",
                    "Delay analysis"):
        assert heading in text, heading
    for png in ("fig-pr.png", "fig-golf-a.png", "fig-drone-ab.png"):
        assert (tmp_path / "results" / "figures" / png).exists()
    assert "| 6.32 |" in text and "ours, paper-fit" in text and "adaptive (reference)" in text
    for png in ("noise/noise.png", "cars/cars.png", "drone/drone.png",
                "delay-analysis/frequency_response.png"):
        assert (tmp_path / "results" / png).exists()
    assert f"({'results/noise/noise.png'})" in text
