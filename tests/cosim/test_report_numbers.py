"""The results report's numbers: standard errors, peaks, crossovers, the lowest-scheme map and
the factor-2 table, against values computed by hand on small synthetic records."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from ris_predictive_control.cosim import gap_report
from ris_predictive_control.cosim.estimates import (Estimate, crossover, format_estimate,
                                                    mean_estimate, paired_difference,
                                                    point_estimate)
from ris_predictive_control.cosim.losses import loss_series, peak_losses
from ris_predictive_control.cosim.results_report import (crossing_lines, lowest_scheme_lines,
                                                         reduce_losses)


def record(per, seed=1, params=None, scenario="ue1", series=None):
    """A sweep record whose losses are the means of the per-realisation values ``per``:
    mode -> window -> list."""
    losses = {m: {w: float(np.mean(v)) for w, v in windows.items()} for m, windows in per.items()}
    rec = {"losses_db": losses, "per_realization": per, "seed": seed, "params": params or {},
           "realizations": len(next(iter(next(iter(per.values())).values()))),
           "scenario": scenario}
    if series:
        rec["peaks"] = series
    return rec


def test_a_point_is_its_realisations_mean_with_their_standard_error():
    e = point_estimate(record({"ops": {"whole": [1.0, 2.0, 3.0]}}), "ops", "whole")
    assert e == Estimate(2.0, 1 / math.sqrt(3), 3)
    one = point_estimate(record({"ops": {"whole": [4.0]}}), "ops", "whole")
    assert one == Estimate(4.0, None, 1)
    assert point_estimate(record({"ops": {"whole": [4.0]}}), "naive", "whole") is None


def test_points_combine_as_independent_or_with_the_shared_bound():
    a, b = Estimate(1.0, 0.3, 10), Estimate(3.0, 0.4, 10)
    assert mean_estimate([a, b]) == Estimate(2.0, 0.25, 20)                  # sqrt(.09+.16)/2
    assert mean_estimate([a, b], independent=False) == Estimate(2.0, 0.35, 20)
    assert mean_estimate([a, Estimate(3.0, None, 1)]).se is None
    assert mean_estimate([None]) is None


def test_reduce_uses_the_bound_when_points_share_seeds():
    recs = [record({"ops": {"whole": [1.0, 3.0]}}, seed=7),
            record({"ops": {"whole": [2.0, 6.0]}}, seed=7)]
    shared = reduce_losses(recs, "ops", "whole")
    assert shared.value == 3.0 and shared.se == pytest.approx((1.0 + 2.0) / 2, rel=1e-12)
    recs[1]["seed"] = 8
    independent = reduce_losses(recs, "ops", "whole")
    assert independent.se == pytest.approx(math.hypot(1.0, 2.0) / 2, rel=1e-12)
    assert reduce_losses(recs, "ops", "whole", "max").value == 4.0


def test_peaks_are_defined_at_every_step_and_over_one_fix_period():
    """Two realisations, T = 1 s, T_M = 2 s. Losses per step: r0 = 0 1 5 1 0 0, r1 = 0 3 1 3 0 0
    -> mean 0 2 3 2 0 0: step peak 3 at t = 2 (values 5, 1: se 2); two-step means
    r0 .5 3 3 .5 0, r1 1.5 2 2 1.5 0 -> mean 1 2.5 2.5 1 0: peak 2.5 first at the window
    [1, 2], centred t = 1.5, values 3, 2: se 0.5."""
    ideal = np.zeros((2, 6))
    loss = np.array([[0, 1, 5, 1, 0, 0], [0, 3, 1, 3, 0, 0]], float)
    peaks = peak_losses({"ideal": ideal, "ops": ideal - loss}, 1.0, 2.0)["ops"]
    assert peaks["step"] == {"db": 3.0, "t": 2.0, "se": 2.0}
    assert peaks["fix_period"] == {"db": 2.5, "t": 1.5, "se": pytest.approx(0.5, rel=1e-12)}
    single = peak_losses({"ideal": ideal[:1], "ops": -loss[:1]}, 1.0, 2.0)["ops"]
    assert single["step"]["se"] is None and single["fix_period"]["db"] == 3.0


def test_loss_series_carries_the_standard_error_of_each_bin():
    ideal = np.zeros((2, 4))
    loss = np.array([[1.0, 3.0, 0.0, 0.0], [3.0, 5.0, 2.0, 2.0]])
    series = loss_series({"ideal": ideal, "ops": -loss}, 1.0, 2.0)
    assert series["ops"] == [3.0, 1.0]                  # bins (2, 4) and (0, 2): means 3, 1
    assert series["se"]["ops"] == pytest.approx([1.0, 1.0], rel=1e-12)   # |4 - 2| / 2


def test_crossover_interpolates_the_first_sign_change():
    # a - b = -1, -0.5, 2: zero a fifth of the way from x = 1 to x = 2
    assert crossover([0.0, 1.0, 2.0], [0.0, 1.0, 4.0], [1.0, 1.5, 2.0]) == pytest.approx(1.2)
    assert crossover([0.0, 1.0], [1.0, 2.0], [0.0, 0.0]) is None        # never below
    assert crossover([0.0, 1.0], [0.0, 0.0], [1.0, 2.0]) is None        # never above


def _lines_study(**plot):
    return SimpleNamespace(plot={"kind": "lines", "x": "sigma_n", **plot}, axes={"sigma_n": []},
                           parameters={}, crossings=[{"mode": "ops", "other": "naive",
                                                      "paper": "up to 1 m"}])


def test_crossing_is_reported_in_log_x_with_the_points_around_it():
    """ops - naive = -1 dB at 0.1 m and +1 dB at 10 m: halfway in log10, 1 m."""
    recs = [record({"ops": {"whole": [v - 1, v + 1]}, "naive": {"whole": [n, n]}},
                   params={"sigma_n": s}, seed=i)
            for i, (s, v, n) in enumerate([(0.1, 1.0, 2.0), (10.0, 5.0, 4.0)])]
    text = " ".join(crossing_lines(_lines_study(xscale="log"), recs))
    assert "sigma_n = 1 (between 0.1, where ops - naive = -1.000 ± 1 dB, and 10, 1.000 ± 1 dB)" \
        in text and "paper: up to 1 m" in text
    linear = " ".join(crossing_lines(_lines_study(), recs))
    assert "sigma_n = 5" in linear


def test_paired_difference_uses_the_same_realisations():
    rec = record({"ops": {"whole": [1.0, 2.0, 6.0]}, "naive": {"whole": [0.0, 1.0, 3.0]}})
    d = paired_difference(rec, "ops", "naive", "whole")
    assert d.value == pytest.approx(5 / 3) and d.se == pytest.approx(
        np.std([1.0, 1.0, 3.0], ddof=1) / math.sqrt(3))


def test_lowest_scheme_map_marks_differences_within_two_standard_errors():
    study = SimpleNamespace(plot={"kind": "surface", "x": "x", "y": "y"}, axes={},
                            parameters={})
    clear = record({"naive": {"whole": [5.0, 5.0]}, "ops": {"whole": [1.0, 1.2]},
                    "opa": {"whole": [2.0, 2.0]}}, params={"x": 1.0, "y": 2.0})
    close = record({"naive": {"whole": [5.0, 5.0]}, "ops": {"whole": [1.0, 3.0]},
                    "opa": {"whole": [2.0, 2.1]}}, params={"x": 3.0, "y": 2.0})
    table = "\n".join(lowest_scheme_lines(study, [clear, close]))
    assert "| y = 2 | ops | ops ~ |" in table


def test_format_estimate():
    fmt = lambda v: f"{v:.3f}"                                           # noqa: E731
    assert format_estimate(Estimate(4.3161, 0.0213, 100), fmt) == "4.316 ± 0.021"
    assert format_estimate(Estimate(4.3161, None, 1), fmt) == "4.316"
    assert format_estimate(None, fmt) == "-"


def test_gap_rows_double_the_baseline_for_amplitude_db_and_judge_reproduction():
    per = {("ue1", "whole"): 4.2, ("ue4", "whole"): 5.0, ("ue2-diesel", "7-11 s"): 3.0,
           ("ue2-electric", "7-11 s"): 3.5}
    recs = [record({m: {w: [v, v + 0.2], "settled": [v, v]} for m in ("naive", "ops", "opa")},
                   scenario=s, params={"scenario": s}, seed=i)
            for i, ((s, w), v) in enumerate(per.items())]
    study = SimpleNamespace(figure=gap_report.GAP_FIGURE, axes={"scenario": list(per)},
                            description="factor-2 hypothesis: the baseline")
    rows = gap_report.gap_rows({"gap-baseline": SimpleNamespace(study=study, records=recs)})
    assert [label.split(" [")[0] for label, _ in rows][0] == "the baseline"
    base, settled, doubled = (cells for _, cells in rows)
    assert base[("ue4", "naive")] == Estimate(5.1, pytest.approx(0.1), 2)
    assert settled[("ue4", "naive")].value == 5.0
    assert doubled[("ue2-diesel", "naive")].value == pytest.approx(6.2)
    assert doubled[("ue2-diesel", "naive")].se == pytest.approx(0.2)
    assert not gap_report.reproduces(base)          # UE4 5.1 against 10
    assert not gap_report.reproduces(doubled)       # UE1 8.6 against 4.3
    fits = {k: Estimate(gap_report.PAPER[k] * 1.1, 0.1, 2) for k in gap_report.PAPER}
    assert gap_report.reproduces(fits)
    assert not gap_report.reproduces({**fits, ("ue4", "naive"): Estimate(11.6, 0.1, 2)})


def test_the_same_point_in_two_studies_is_found_and_compared():
    """Two studies that reach UE1 at sigma_n = 0.1 m, t_d = 20 ms by different routes (an axis
    in one, a parameter in the other) computed the same point; a third point is not shared."""
    from ris_predictive_control.cosim.cross_check import comparisons
    from ris_predictive_control.cosim.sweep.study import study_from_data

    def study(name, parameters, axes):
        return study_from_data({"name": name, "scenario": "ue1", "modes": ["ops"],
                                "parameters": {"profile": "paper-fit", **parameters},
                                "axes": axes, "plot": {"kind": "lines", "x": list(axes)[0]}})
    a = study("a", {"sigma_n": 0.1}, {"t_d": [0.02, 0.05]})
    b = study("b", {"t_d": 0.02, "realizations": 4}, {"sigma_n": [0.1]})
    recs_a = [record({"ops": {"whole": [1.0, 1.2]}}, params={"profile": "paper-fit",
                                                            "sigma_n": 0.1, "t_d": t})
              for t in (0.02, 0.05)]
    rec_b = record({"ops": {"whole": [2.0, 2.2, 2.0, 2.2]}},
                   params={"profile": "paper-fit", "t_d": 0.02, "realizations": 4,
                           "sigma_n": 0.1})
    rows = comparisons({"a": SimpleNamespace(study=a, records=recs_a),
                        "b": SimpleNamespace(study=b, records=[rec_b])})
    assert len(rows) == 1
    label, first, other, mode, ea, eb, z, agrees = rows[0]
    assert (first, other, mode) == ("a", "b", "ops") and "sigma_n = 0.1 m, t_d = 20 ms" in label
    se = math.hypot(0.1, np.std([2.0, 2.2, 2.0, 2.2], ddof=1) / 2)
    assert z == pytest.approx((1.1 - 2.1) / se) and not agrees        # 1 dB apart: z ~ -8.9
    rec_b["per_realization"]["ops"]["whole"] = [0.6, 1.6, 0.6, 1.6]
    rec_b["losses_db"]["ops"]["whole"] = 1.1
    assert comparisons({"a": SimpleNamespace(study=a, records=recs_a),
                        "b": SimpleNamespace(study=b, records=[rec_b])})[0][-1]
