"""The loop as an SSP system (docs/ssp.md): the exported ``.ssd`` is valid SSP 1.0, libcosim runs
the archive and reproduces the reference engine step for step for UE1-UE4 and every controller
mode, the live Localizer's own noise agrees with the reference statistically, and what the
timing cannot map is refused with the reason. The libcosim runs are skipped with the reason
when libcosimpy is not installed."""

import os
import zipfile
from pathlib import Path

import fmpy
import numpy as np
import pytest
from lxml import etree

from ris_predictive_control.controller.observer import MODE_NUMBERS
from ris_predictive_control.cosim.cli import main
from ris_predictive_control.cosim.engines import batch as batch_engine
from ris_predictive_control.cosim.engines import reference as reference_engine
from ris_predictive_control.cosim.engines.ssp import live_draw, localizer_seed
from ris_predictive_control.cosim.estimates import standard_error
from ris_predictive_control.cosim.losses import realization_losses
from ris_predictive_control.cosim.realization import draw, draw_ues, realization_seeds
from ris_predictive_control.cosim.run import simulate
from ris_predictive_control.cosim.scenarios import available_scenarios, load_scenario
from ris_predictive_control.cosim.ssp import (CONNECTIONS, check_exportable, connections,
                                              parameters, system_xml, timing, write_archive)
from ris_predictive_control.plant.fmu import PLANT_MODELS, plant_fmu_path

CONTROLLER_MODES = list(MODE_NUMBERS)
SCHEMA = Path(fmpy.__file__).parent / "ssp" / "schema" / "SystemStructureDescription.xsd"
P_TOL = 1e-9        # dB
# UE1 runs its whole 3 s; tdma (four UEs) its first 0.15 s; the others their first 0.6 s (every
# step compared; CI time)
DURATION = {"ue1": None, "tdma": 0.15}


def _fmus_or_skip():
    try:
        for model in PLANT_MODELS:
            plant_fmu_path(model, 2)
    except FileNotFoundError as exc:
        pytest.skip(str(exc))


def _libcosim_or_skip():
    _fmus_or_skip()
    pytest.importorskip("libcosimpy", reason="libcosimpy is not installed (pip install "
                        "libcosimpy): no SSP engine to run the archive")


def _schema():
    return etree.XMLSchema(etree.parse(str(SCHEMA)))


@pytest.mark.parametrize("mode", CONTROLLER_MODES)
@pytest.mark.parametrize("localizer", ["replay", "live"])
def test_the_ssd_of_every_mode_is_valid_ssp(mode, localizer):
    cfg = load_scenario("ue1", sigma_n=0.2).config
    document = etree.fromstring(system_xml("ue1", parameters(cfg, mode, localizer, 3), 1.5)
                                .encode())
    schema = _schema()
    assert schema.validate(document), schema.error_log
    ns = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
          "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues"}
    assert len(document.findall(".//ssd:Connection", ns)) == len(CONNECTIONS) == 913
    bound = {p.get("name"): p for p in document.findall(
        ".//ssd:Component[@name='controller']//ssv:Parameter", ns)}
    assert bound["mode"].find("ssv:Integer", ns).get("value") == str(MODE_NUMBERS[mode])


def test_a_broken_ssd_fails_the_schema():
    """The schema check can fail: a connection needs its end connector."""
    cfg = load_scenario("ue1").config
    text = system_xml("ue1", parameters(cfg, "opa", "replay", 0), 1.5)
    broken = text.replace(' endConnector="p[1]"', "", 1)
    assert not _schema().validate(etree.fromstring(broken.encode()))


def test_the_archive_holds_the_system_and_the_four_fmus(tmp_path):
    _fmus_or_skip()
    sc = load_scenario("ue1", duration=0.2, sigma_n=0.3)
    seeds = realization_seeds(sc.config)[0]
    drawn = draw_ues(sc, seeds)
    fix_t, fix_y = drawn.fixes[0]
    path = write_archive(tmp_path / "ue1.ssp", sc, "ops", drawn, seed=localizer_seed(seeds))
    with zipfile.ZipFile(path) as archive:
        names = set(archive.namelist())
        assert {"SystemStructure.ssd", "resources/trajectory.fmu", "resources/localizer.fmu",
                "resources/controller.fmu", "resources/channel.fmu"} <= names
        assert _schema().validate(etree.fromstring(archive.read("SystemStructure.ssd")))
        with archive.open("resources/localizer.fmu") as inner, zipfile.ZipFile(inner) as fmu:
            fixes = fmu.read("resources/fixes.csv").decode().splitlines()
    assert fixes[0] == "t,x,y,z" and len(fixes) == 1 + len(fix_t)
    assert float(fixes[1].split(",")[1]) == fix_y[0, 0]        # the run's noisy fix, exactly


@pytest.mark.parametrize("sigma_n", [0.0, 0.5])
@pytest.mark.parametrize("name", available_scenarios())
def test_libcosim_runs_the_ssp_as_the_reference_engine(name, sigma_n):
    """Every controller mode; sigma_n = 0 with the live Localizer (no noise: the same fixes) and
    noisy fixes replayed. Per-step P_r (and the ideal benchmark P_ideal) to 1e-9 dB, r_hat to
    1e-9 m, and the window losses to 1e-9 dB."""
    _libcosim_or_skip()
    options = {} if DURATION.get(name, 0.6) is None else {"duration": DURATION.get(name, 0.6)}
    sc = load_scenario(name, sigma_n=sigma_n, seed=11, realizations=1, **options)
    modes = ["ideal"] + CONTROLLER_MODES
    ref = simulate(sc, modes, "reference")
    ssp = simulate(sc, modes, "ssp", localizer="live" if sigma_n == 0 else "replay")
    for m in modes:
        np.testing.assert_allclose(ssp.power_dbm[m], ref.power_dbm[m], rtol=0, atol=P_TOL,
                                   err_msg=m)
        np.testing.assert_allclose(ssp.r_hat[m], ref.r_hat[m], rtol=0, atol=1e-9, err_msg=m)
    for m, losses in ref.losses_db.items():
        for window, loss in losses.items():
            assert ssp.losses_db[m][window] == pytest.approx(loss, abs=P_TOL), (m, window)
    # the comparison can fail: the stale settings lose far more than the tolerance
    assert np.abs(ssp.power_dbm["naive"] - ssp.power_dbm["ideal"]).max() > 1e3 * P_TOL


def test_the_live_localizer_is_its_python_twin_in_the_loop(monkeypatch):
    """With the live Localizer drawing its own noise and dropouts in libcosim, the loop equals
    the reference engine fed with plant/noise.py's fixes, step for step."""
    _libcosim_or_skip()
    sc = load_scenario("ue1", profile="paper-fit", duration=0.8, sigma_n=0.4, dropout=0.2,
                       realizations=2, seed=5)
    modes = ["ideal", "naive", "ops", "kf-cv"]
    ssp = simulate(sc, modes, "ssp", localizer="live")
    monkeypatch.setattr(reference_engine, "draw_ues", live_draw)
    ref = simulate(sc, modes, "reference")
    for m in modes:
        np.testing.assert_allclose(ssp.power_dbm[m], ref.power_dbm[m], rtol=0, atol=P_TOL)
    np.testing.assert_array_equal(ssp.fix_y, ref.fix_y)
    numpy_fixes = draw(sc, realization_seeds(sc.config)[0])[3]
    assert not np.array_equal(ssp.fix_y[0], numpy_fixes[0])     # its own noise, not numpy's
    assert len(ssp.fix_t) < 9                                     # 9 fixes due, some dropped


def test_the_live_localizers_noise_gives_the_reference_mean_loss(monkeypatch):
    """Mean settled loss over 100 seeds (UE1, sigma_n = 0.5 m): the Localizer FMU's generator
    (its Python twin, equal to it in the loop above) against numpy's, within three standard
    errors of the difference; a fixed seed set."""
    sc = load_scenario("ue1", profile="paper-fit", sigma_n=0.5, realizations=100, seed=2026)
    modes = ["ideal", "naive", "ops", "opa"]
    numpy_noise = simulate(sc, modes, "batch")          # the reference's numbers, faster
    monkeypatch.setattr(batch_engine, "draw_ues", live_draw)
    fmu_noise = simulate(sc, modes, "batch")
    for m in modes[1:]:
        a, b = (realization_losses(r.power_dbm, r.windows)[m]["settled"]
                for r in (numpy_noise, fmu_noise))
        se = np.hypot(standard_error(a), standard_error(b))
        assert abs(np.mean(a) - np.mean(b)) <= 3 * se, (m, np.mean(a), np.mean(b), se)
        assert not np.array_equal(a, b)                    # two independent noise sources


TDMA_MODES = ["ideal", "naive", "opa", "kf-cv"]


def _tdma(**overrides):
    """The tdma scenario (four UE kinds) on the FMI 2 FMUs' 30 x 30 RIS, briefly."""
    return load_scenario("tdma", **{**dict(M=30, N=30, duration=0.1, realizations=1, seed=3,
                                           sigma_n=0.3), **overrides})


@pytest.mark.parametrize("K, switch_ahead", [(4, True), (2, False)])
def test_the_tdma_ssd_is_valid_ssp(K, switch_ahead):
    cfg = _tdma(K=K, switch_ahead=switch_ahead).config
    values = parameters(cfg, "opa", "replay", list(range(K)))
    assert values["announcer"]["lead"] == (cfg.t_d_hat if switch_ahead else 0.0)
    document = etree.fromstring(system_xml("tdma", values, 0.2).encode())
    schema = _schema()
    assert schema.validate(document), schema.error_log
    ns = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription"}
    links = document.findall(".//ssd:Connection", ns)
    # per UE: p to its localizer and to the scheduler, its fix to the controller; the
    # receiving UE's p to the channel; the announcer names the controller's UE
    assert len(links) == len(connections(K)) == 10 * K + 3 + 1 + 903
    names = [c.get("name") for c in document.findall(".//ssd:Component", ns)]
    assert names == ([f"trajectory{k}" for k in range(1, K + 1)]
                     + [f"localizer{k}" for k in range(1, K + 1)]
                     + ["controller", "scheduler", "announcer", "channel"])
    sources = {c.get("source") for c in document.findall(".//ssd:Component", ns)}
    assert sources == {f"resources/{m}.fmu" for m in ("trajectory", "localizer", "controller",
                                                      "scheduler", "channel")}
    assert values["localizer2"]["fix_file"] == "fixes2.csv"
    assert values["controller"]["K"] == values["scheduler"]["K"] == K
    ends = {(c.get("startElement"), c.get("endElement"), c.get("endConnector")) for c in links}
    assert ("scheduler", "channel", "p[1]") in ends
    assert ("trajectory1", "channel", "p[1]") not in ends
    assert ("announcer", "controller", "ue") in ends


@pytest.mark.parametrize("overrides", [dict(K=2, switch_ahead=False, slot=0.007),
                                       dict(K=3, t_d=0.015, slot=0.005)])
def test_libcosim_runs_tdma_as_the_reference(overrides):
    """K UEs in turn (TDMA), noisy fixes replayed: per-step P_r, P_ideal and r_hat, and every
    window's loss (whole, ue-1 .. ue-K) as the reference's to P_TOL (K = 4 and every mode: the
    tdma scenario in the test above)."""
    _libcosim_or_skip()
    sc = _tdma(**overrides)
    ref = simulate(sc, TDMA_MODES, "reference")
    ssp = simulate(_tdma(**overrides), TDMA_MODES, "ssp")
    for m in TDMA_MODES:
        np.testing.assert_allclose(ssp.power_dbm[m], ref.power_dbm[m], rtol=0, atol=P_TOL,
                                   err_msg=m)
        np.testing.assert_allclose(ssp.r_hat[m], ref.r_hat[m], rtol=0, atol=1e-9, err_msg=m)
    assert f"ue-{sc.config.K}" in ref.losses_db["opa"]
    for m, losses in ref.losses_db.items():
        for window, loss in losses.items():
            assert ssp.losses_db[m][window] == pytest.approx(loss, abs=P_TOL), (m, window)
    # the comparison can fail: another UE's position loses far more than the tolerance
    assert np.abs(ssp.power_dbm["naive"] - ssp.power_dbm["ideal"]).max() > 1e3 * P_TOL


def test_tdma_live_localizers_are_their_python_twins_in_the_loop(monkeypatch):
    """Each UE's live Localizer draws its own seeded noise: the loop equals the reference fed
    with plant/noise.py's fixes of every UE."""
    _libcosim_or_skip()
    sc = _tdma(K=2, dropout=0.2, T_M=0.02)
    modes = ["ideal", "opa"]
    ssp = simulate(sc, modes, "ssp", localizer="live")
    monkeypatch.setattr(reference_engine, "draw_ues", live_draw)
    ref = simulate(sc, modes, "reference")
    for m in modes:
        np.testing.assert_allclose(ssp.power_dbm[m], ref.power_dbm[m], rtol=0, atol=P_TOL)
    drawn = live_draw(sc, realization_seeds(sc.config)[0])
    assert not np.array_equal(drawn.fixes[0][1][1:], drawn.fixes[1][1][1:])


@pytest.mark.parametrize("override, problem", [
    (dict(t_d=0.001), "t_d >= 2 T"),
    (dict(t_d_hat=0.0), "t_d_hat >= 2 T"),
    (dict(T_M=0.002), "T_M >= 3 T"),
    (dict(M=20), "fixed 30 x 30 RIS"),
    (dict(T=1.5e-10, T_M=0.1, duration=1e-8), "whole number of nanoseconds"),
    (dict(K=5), "at most 4 UEs"),
])
def test_what_the_timing_cannot_map_is_refused(override, problem):
    cfg = load_scenario("ue1", **override).config
    with pytest.raises(ValueError, match=problem):
        check_exportable(cfg, "opa", "replay")


def test_other_refusals():
    cfg = load_scenario("ue1", jitter=0.01).config
    with pytest.raises(ValueError, match="no timing jitter"):
        check_exportable(cfg, "opa", "live")
    check_exportable(cfg, "opa", "replay")                  # replay plays jittered fixes
    with pytest.raises(ValueError, match="P_ideal"):
        check_exportable(cfg, "ideal", "replay")
    with pytest.raises(ValueError, match="localizer must be one of"):
        check_exportable(cfg, "opa", "recorded")


def test_timing_is_the_documented_mapping():
    cfg = load_scenario("ue1", t_d=0.03, t_d_hat=0.025).config
    tm = timing(cfg)
    assert tm == pytest.approx({"lag": 0.001, "t_d_hat": 0.023, "horizon": cfg.horizon + 0.002,
                                "t_d": 0.029})
    # TDMA: the position passes the scheduler, a step later, so the delay line keeps all of t_d
    tdma = timing(load_scenario("tdma", t_d=0.03, t_d_hat=0.025).config)
    assert tdma == pytest.approx({**tm, "t_d": 0.03, "scheduler_lag": 0.001})


def test_ris_cosim_ssp_writes_an_archive_and_refuses_in_one_line(tmp_path, capsys):
    _fmus_or_skip()
    out = tmp_path / "ue3.ssp"
    assert main(["ssp", "ue3", "--mode", "kf-ca", "--duration", "0.2", "--sigma-n", "0.3",
                 "--realization", "2", "--out", str(out)]) == 0
    assert "wrote" in capsys.readouterr().out
    with zipfile.ZipFile(out) as archive:
        assert "SystemStructure.ssd" in archive.namelist()
    assert main(["ssp", "ue1", "--td", "0", "--out", str(tmp_path / "x.ssp")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("ris-cosim: error: the SSP export needs t_d >= 2 T") and err.count("\n") == 1
    assert not (tmp_path / "x.ssp").exists()
    assert main(["run", "ue1", "--localizer", "live", "--out", str(tmp_path / "o")]) == 2
    assert "--localizer applies to the ssp engine only" in capsys.readouterr().err
    assert main(["ssp", "ue1", "--out", str(tmp_path / "x.zip")]) == 2
    assert "must name an .ssp file" in capsys.readouterr().err


def test_ris_cosim_ssp_writes_a_tdma_archive(tmp_path, capsys):
    _fmus_or_skip()
    out = tmp_path / "x.ssp"
    assert main(["ssp", "tdma", "--duration", "0.1", "--sigma-n", "0.3", "--out", str(out)]) == 0
    assert "4 UEs (TDMA" in capsys.readouterr().out
    with zipfile.ZipFile(out) as archive:
        names = set(archive.namelist())
        assert {"SystemStructure.ssd", "resources/trajectory.fmu", "resources/localizer.fmu",
                "resources/controller.fmu", "resources/scheduler.fmu",
                "resources/channel.fmu"} == names
        document = etree.fromstring(archive.read("SystemStructure.ssd"))
        with archive.open("resources/trajectory.fmu") as inner, zipfile.ZipFile(inner) as fmu:
            tables = {n for n in fmu.namelist() if n.startswith("resources/trajectory")}
    assert _schema().validate(document)
    assert tables - {"resources/trajectory.csv"} == {f"resources/trajectory{k}.csv"
                                                     for k in (1, 2, 3, 4)}
    assert main(["ssp", "tdma", "--ues", "5", "--out", str(tmp_path / "y.ssp")]) == 2
    assert "at most 4 UEs" in capsys.readouterr().err


def test_ris_cosim_run_engine_ssp_writes_the_usual_outputs(tmp_path, capsys):
    _libcosim_or_skip()
    out = tmp_path / "run"
    assert main(["run", "ue1", "--engine", "ssp", "--duration", "0.4", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "engine ssp" in printed
    for name in ("summary.json", "timeseries.csv", "power.png", "trajectory.png"):
        assert (out / name).is_file()
    assert os.path.getsize(out / "timeseries.csv") > 0
