"""The RIS phase-quantisation section of the results report (a study with a ``bits`` axis, the
shipped ``bits``): the ideal beam's quantisation loss beside the literature's uniform-
quantisation figure and beside what the tables alone predict for a large array, then every
scheme's loss against continuous phase per phase resolution and sigma_n.
"""

import numpy as np

from ..controller.lut import quantisation_loss_db
from .engines.reference import ReferenceEngine, bin_reflection
from .estimates import format_estimate, markdown_table, mean_estimate, point_estimate
from .run import QUANTISED_IDEAL, run_lut
from .scenarios import RunConfig, load_scenario

# the agreement with the literature's figures, dB (1 and 2 bits, ideal reflection)
AGREEMENT_DB = 0.5
# a standard error this small is rounding: the value is the same in every realisation
ROUNDING_DB = 1e-12


def large_array_gain(reflection, bits, unit_amplitude=False):
    """|mean over the L bins of Gamma(bin) exp(-j theta_bin)|: the field of a large array whose
    desired phases are uniform on the circle, with the table of ``bits`` (1..4 or
    "continuous"), relative to unit-amplitude cells with exact phases. ``unit_amplitude``:
    every |Gamma| set to 1 (the cell's phases only)."""
    config = RunConfig(reflection=reflection, bits=bits)
    lut = run_lut(config, None, ReferenceEngine)
    gamma = bin_reflection(config, lut)
    if gamma is None:
        return 1.0                          # every phase exact
    if unit_amplitude:
        gamma = np.exp(1j * np.angle(gamma))
    return float(abs(np.mean(gamma * np.exp(-1j * lut.centres))))


def table_loss_db(reflection, bits, unit_amplitude=False):
    """The large-array quantisation loss, dB, of the ``bits`` table against the continuous one
    (:func:`large_array_gain`); for ideal reflection the literature's figure up to the bins."""
    return 20.0 * np.log10(large_array_gain(reflection, "continuous", unit_amplitude)
                           / large_array_gain(reflection, bits, unit_amplitude))


def _reflection(record):
    """A record's reflection model: its parameter, else its scenario's under its profile."""
    if "reflection" in record["params"]:
        return record["params"]["reflection"]
    return load_scenario(record["scenario"], profile=record["profile"]).config.reflection


def _cell(e, fmt):
    """An estimate as a cell; one that is the same in every realisation (the ideal beam on a
    deterministic path) without its rounding-sized standard error."""
    if e is not None and e.se is not None and e.se <= ROUNDING_DB:
        e = e._replace(se=None)
    return format_estimate(e, fmt)


def _bits_label(bits):
    return bits if isinstance(bits, str) else f"{bits} bit{'s' if bits > 1 else ''}"


def quantisation_rows(records, window):
    """{reflection: {bits: Estimate of ideal-q's loss}} (the mean over the other axes' points,
    which share the one deterministic value), for the integer bits of the study's axis."""
    out = {}
    for r in records:
        if isinstance(r["params"]["bits"], int):
            out.setdefault(_reflection(r), {}).setdefault(r["params"]["bits"], []).append(
                point_estimate(r, QUANTISED_IDEAL, window))
    return {refl: {b: mean_estimate(e, independent=False) for b, e in sorted(per.items())}
            for refl, per in out.items()}


def quantisation_lines(study, records, fmt):
    """Markdown: the quantisation-loss table (literature, ours, the tables' large-array
    estimate), the agreement sentence and the schemes' losses; [] for a study without a
    ``bits`` axis. ``fmt`` formats a loss."""
    if "bits" not in study.axes:
        return []
    window = study.plot.get("window", "whole")
    ours = quantisation_rows(records, window)
    bits = [b for b in study.axes["bits"] if isinstance(b, int)]
    header = ["bits", "literature: -20 log10 sinc(pi / 2^B)"]
    for refl in ours:
        header += [f"ours, {refl}", f"ours - literature, {refl}", f"table, large array, {refl}"]
        header += [f"phase only, {refl}"] if refl != "ideal" else []
    rows = []
    for b in bits:
        row = [b, fmt(quantisation_loss_db(b))]
        for refl, per in ours.items():
            e = per.get(b)
            row += [_cell(e, fmt),
                    "-" if e is None else f"{e.value - quantisation_loss_db(b):+.3f}",
                    fmt(table_loss_db(refl, b))]
            row += [fmt(table_loss_db(refl, b, unit_amplitude=True))] if refl != "ideal" else []
        rows.append(row)
    lines = [f"**Quantisation loss of the ideal beam** (`{QUANTISED_IDEAL}`, `{window}` window, "
             "dB, against the ideal beam with continuous phase under the same reflection; "
             "exact: the same in every realisation)", "", markdown_table(header, rows), ""]
    lines += _agreement_lines(ours, fmt)
    lines += _scheme_lines(study, records, window, fmt)
    return lines


def _agreement_lines(ours, fmt):
    """One sentence per reflection: the 1- and 2-bit losses against the literature's."""
    lines = []
    for refl, per in ours.items():
        pairs = [(b, per[b]) for b in (1, 2) if per.get(b) is not None]
        if not pairs:
            continue
        gaps = [e.value - quantisation_loss_db(b) for b, e in pairs]
        within = all(abs(g) <= AGREEMENT_DB for g in gaps)
        parts = [f"{fmt(e.value)} dB for {_bits_label(b)} ({g:+.3f} dB against "
                 f"{fmt(quantisation_loss_db(b))})" for (b, e), g in zip(pairs, gaps)]
        lines += [f"Under `{refl}` reflection the ideal beam loses " + " and ".join(parts)
                  + f": {'within' if within else 'not within'} {AGREEMENT_DB} dB of the "
                  "uniform-quantisation figures." + _split(refl, pairs, fmt), ""]
    return lines


def _split(reflection, pairs, fmt):
    """For a cell other than the ideal one: how much of the difference from the literature the
    tables put on the span (phase only) and how much on the amplitude."""
    if reflection == "ideal":
        return ""
    parts = []
    for b, _ in pairs:
        phase_only = table_loss_db(reflection, b, unit_amplitude=True)
        parts.append(f"{fmt(quantisation_loss_db(b) - phase_only)} dB from the span and "
                     f"{fmt(phase_only - table_loss_db(reflection, b))} dB from the amplitude "
                     f"for {_bits_label(b)}")
    return (" The tables' large-array estimate puts " + ", ".join(parts)
            + " of the difference (columns `phase only` and `table, large array`).")


def _scheme_lines(study, records, window, fmt):
    """The table of every reported mode's loss per reflection, sigma_n and bits."""
    bits = study.axes["bits"]
    others = [a for a in study.axes if a != "bits"]
    groups = {}
    for r in records:
        groups.setdefault(tuple(r["params"].get(a) for a in others), {})[r["params"]["bits"]] = r
    rows = []
    for key, by_bits in groups.items():
        for mode in study.reported_modes:
            rows.append(list(key) + [mode] + [
                _cell(point_estimate(by_bits[b], mode, window), fmt)
                if b in by_bits else "-" for b in bits])
    return [f"**Loss against continuous phase** (`{window}` window, dB, mean ± standard error "
            f"over the realisations; `{QUANTISED_IDEAL}` exact)", "",
            markdown_table(others + ["mode"] + [_bits_label(b) for b in bits], rows), ""]
