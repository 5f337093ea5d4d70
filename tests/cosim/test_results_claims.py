"""The committed results report says only what its data show: each claim the studies' notes
make in words is recomputed here from the committed points (docs/results/<study>/points.jsonl),
and every stochastic number in docs/results.md carries its standard error."""

import json
import re
from pathlib import Path

import numpy as np
import pytest

from ris_predictive_control.controller.lut import quantisation_loss_db
from ris_predictive_control.cosim.sweep.study import load_study

ROOT = Path(__file__).parents[2]
RESULTS = ROOT / "docs" / "results"
PAPER_MODES = ("naive", "ops", "opa")
REFERENCE_MODES = ("kf-cv", "kf-ca", "imm", "adaptive")


def points(study):
    path = RESULTS / study / "points.jsonl"
    if not path.exists():
        pytest.skip(f"{path} is not committed")
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def loss(rec, mode, window="whole"):
    return rec["losses_db"][mode][window]


def of_profile(recs, profile):
    return [r for r in recs if r["params"]["profile"] == profile]


def test_noise_plateau_ratio_is_1_44_not_2():
    """noise.json: 'the as-printed plateau is 1.44 times the paper-fit one (40.05 against
    27.89 dB for naive)'."""
    recs = points("noise")
    plateau = {p: np.mean([loss(r, "naive") for r in of_profile(recs, p)
                           if r["params"]["sigma_n"] > 20]) for p in ("as-printed", "paper-fit")}
    assert round(plateau["as-printed"], 2) == 40.05 and round(plateau["paper-fit"], 2) == 27.89
    assert round(plateau["as-printed"] / plateau["paper-fit"], 2) == 1.44


def test_kalman_filters_beat_ops_above_5_cm():
    """noise.json: 'The Kalman filters reach lower losses than OPS at every noise level above
    about 0.05 m'."""
    for r in points("noise"):
        if r["params"]["sigma_n"] > 0.05:
            for m in REFERENCE_MODES:
                assert loss(r, m) < loss(r, "ops"), (r["params"], m)


def test_drone_naive_is_lowest_from_1_m_and_opa_is_above_naive_on_average():
    """drone.json: 'from sigma_n = 1 m on naive is the lowest of the three at every distance
    ... over the whole surface OPA's mean is above naive's'."""
    recs = points("drone")
    for r in recs:
        if r["params"]["sigma_n"] >= 1.0 - 1e-9:
            assert min(PAPER_MODES, key=lambda m: loss(r, m)) == "naive", r["params"]
    for profile in ("paper-fit", "as-printed"):
        mine = of_profile(recs, profile)
        assert np.mean([loss(r, "opa") for r in mine]) > np.mean([loss(r, "naive") for r in mine])


def test_gauss_markov_claims():
    """gauss-markov.json: naive about half the paper's ~10 dB; OPS lowest at most points but
    not all; OPA above naive at alpha = 0.95, sigma_beta = 20 m/s; KF-CA trails OPS the most of
    the reference predictors."""
    recs = points("gauss-markov")
    fit = of_profile(recs, "paper-fit")
    assert 4.0 < np.mean([loss(r, "naive") for r in fit]) < 6.0
    for r in recs:                      # OPS lowest, or within 2 se / rounding of the lowest
        best = min(PAPER_MODES, key=lambda m: loss(r, m))
        d = np.subtract(r["per_realization"]["ops"]["whole"], r["per_realization"][best]["whole"])
        se = np.std(d, ddof=1) / np.sqrt(len(d))
        assert np.mean(d) <= max(2 * se, 1e-12), r["params"]
    for profile in ("paper-fit", "as-printed"):
        at = [r for r in of_profile(recs, profile)
              if r["params"]["alpha"] == 0.95 and r["params"]["sigma_beta"] == 20.0]
        assert len(at) == 1 and loss(at[0], "opa") > loss(at[0], "naive"), profile
        worst = {m: max(loss(r, m) - loss(r, "ops") for r in of_profile(recs, profile))
                 for m in REFERENCE_MODES}
        assert max(worst, key=worst.get) == "kf-ca", worst


def test_opa_settled_loss_on_a_constant_acceleration_is_rounding():
    """td.json: OPA's settled loss is zero up to rounding, of order 1e-17 dB."""
    for r in points("td"):
        assert abs(loss(r, "opa", "settled")) < 1e-15, r["params"]


def test_the_floor_falls_with_run_length_and_the_settled_loss_does_not():
    """duration.json: the whole-window floor of OPS and OPA falls as the run gets longer; the
    settled window stays nearly constant (within 0.05 dB)."""
    recs = sorted(points("duration"), key=lambda r: r["params"]["duration"])
    for m in ("ops", "opa"):
        whole = [loss(r, m) for r in recs]
        assert all(a > b for a, b in zip(whole, whole[1:])), (m, whole)
        settled = [loss(r, m, "settled") for r in recs]
        assert max(settled) - min(settled) < 0.05, (m, settled)


def _tables(text):
    """(section heading, header cells, rows of cells) of every Markdown table."""
    heading, lines = "", text.splitlines()
    for i, line in enumerate(lines):
        if line.startswith("## "):
            heading = line
        if line.startswith("|") and i + 1 < len(lines) and lines[i + 1].startswith("|---"):
            header = [c.strip() for c in line.strip("|").split("|")]
            rows = []
            for row in lines[i + 2:]:
                if not row.startswith("|"):
                    break
                rows.append([c.strip() for c in row.strip("|").split("|")])
            yield heading, header, rows


def test_every_stochastic_number_of_the_report_has_its_standard_error():
    md = ROOT / "docs" / "results.md"
    text = md.read_text()
    checked = 0
    for heading, header, rows in _tables(text):
        name = re.search(r": ([A-Za-z0-9._-]+)$", heading)
        if not (name and header[:2] == ["mode", "paper"]):
            continue
        study = load_study(name.group(1))
        stochastic = study.parameters.get("realizations", 1) > 1 or any(
            r["realizations"] > 1 for r in points(study.name))
        for row in rows:
            for cell in row[2:]:
                if stochastic and cell != "-":
                    assert "±" in cell, (heading, row)
                    checked += 1
    assert checked > 100
    goal = 0
    for heading, header, rows in _tables(text):
        if "realisations" not in header:
            continue                            # the goal tables: one row per point
        first = header.index("realisations") + 1
        stop = next(i for i, h in enumerate(header) if h in ("margin", "target"))
        for row in rows:
            if int(row[first - 1]) > 1:
                for cell in row[first:stop]:
                    assert "±" in cell, (heading, row)
                    goal += 1
    assert goal > 50


def _wrong_ue_all_slot(params, t_d=0.02):
    """The naive switch serves another UE for the whole slot: slots no longer than t_d, and t_d
    not a whole number of schedule cycles K slot."""
    cycles = t_d / (params["K"] * params["slot"])
    return params["K"] > 1 and params["slot"] <= t_d + 1e-12 \
        and abs(cycles - round(cycles)) > 1e-9


def test_tdma_claims():
    """tdma.json: the naive switch loses 17.8 to 43.7 dB where it serves another UE all slot,
    about 18 dB only where that UE is the displaced repeat of the receiving one's kind; prepared
    ahead no mode loses more than 2.4 dB (naive 2.33, the others 1.2 at most) and the sum rate
    of every mode but naive is within 0.4 bit/s/Hz of the ideal's (naive 0.8)."""
    recs = points("tdma")
    study = load_study("tdma")
    wrong = [r for r in recs if not r["params"]["switch_ahead"]
             and _wrong_ue_all_slot(r["params"])]
    values = [loss(r, m) for r in wrong for m in study.modes]
    assert round(min(values), 1) == 17.8 and round(max(values), 1) == 43.7
    near_18 = {(r["params"]["K"], r["params"]["slot"]) for r in wrong
               if max(loss(r, m) for m in study.modes) < 25}
    assert near_18 == {(8, 0.001), (8, 0.005), (16, 0.001), (16, 0.005)}
    for K, slot in near_18:        # the UE t_d back is UE k +- 4 (mod K): the same kind
        assert (round(0.02 / slot) % K) % 4 == 0
    ahead = [r for r in recs if r["params"]["switch_ahead"]]
    assert round(max(loss(r, "naive") for r in ahead), 2) == 2.33
    assert max(loss(r, m) for r in ahead for m in study.modes if m != "naive") <= 1.2
    for r in ahead:
        if "rates" not in r:
            continue
        ideal = np.mean(r["rates"]["ideal"]["whole"])
        for m in study.modes:
            assert ideal - np.mean(r["rates"][m]["whole"]) <= (0.8 if m == "naive" else 0.4)


def test_bits_claims():
    """bits.json and its report section: the ideal beam's quantisation loss is the same in
    every realisation, within 0.5 dB of the uniform-quantisation figure for 1 and 2 bits under
    ideal reflection, below it for every B under varactor reflection, and every loss falls
    with the bits (the points of one sigma_n share their realisations)."""
    recs = points("bits")
    for r in recs:
        per = r["per_realization"]["ideal-q"]["whole"]
        assert max(per) - min(per) <= 1e-12, r["params"]
    for r in recs:
        b = r["params"]["bits"]
        if isinstance(b, int):
            ours, theory = loss(r, "ideal-q"), quantisation_loss_db(b)
            if r["params"]["reflection"] == "ideal" and b <= 2:
                assert abs(ours - theory) <= 0.5, r["params"]
            if r["params"]["reflection"] == "varactor":
                assert ours < theory, r["params"]
    order = [1, 2, 3, 4, "continuous"]
    for refl in ("ideal", "varactor"):
        for sigma in (0.01, 0.1, 1.0):
            line = {r["params"]["bits"]: r for r in recs if r["params"]["reflection"] == refl
                    and r["params"]["sigma_n"] == sigma}
            for mode in ("naive", "ops", "opa", "ideal-q"):
                values = [loss(line[b], mode) for b in order]
                assert all(a > b for a, b in zip(values, values[1:])), (refl, sigma, mode)
