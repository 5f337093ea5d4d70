"""The TDMA study's part of the results report: what the naive switch loses against the setting
prepared for the UE scheduled at t + t_d_hat, slot length by slot length, and the sum rate.

Every sentence is computed from the records: the slot lengths at which preparing ahead wins are
those where, for every mode, the paired loss difference over the shared realisations exceeds
two standard errors (the points of one K share their realisations: the study's
``common_seed``).
"""

from pathlib import Path

from .estimates import format_estimate, markdown_table, point_estimate, sample_estimate
from .plots import plot_switch

TABLE_MODES = ("naive", "opa", "adaptive")
RATE_MODES = ("ideal", "opa")


def _fmt(value):
    return f"{value:.3g}" if abs(value) >= 0.01 else f"{value:.2g}"


def pairs(records, K):
    """slot -> (ahead record, naive-switch record) of one K, in slot order."""
    by = {}
    for r in records:
        p = r["params"]
        if p.get("K") == K:
            by.setdefault(p["slot"], {})[bool(p["switch_ahead"])] = r
    return [(slot, pair[True], pair[False]) for slot, pair in sorted(by.items())
            if True in pair and False in pair]


def _per_realization(record, mode, window="whole"):
    """A record's per-realisation losses of one mode (None if absent)."""
    return record.get("per_realization", {}).get(mode, {}).get(window)


def switch_gain(ahead, now, mode, window="whole"):
    """The :class:`Estimate` of loss(naive switch) - loss(ahead) of one mode at one point,
    paired over the realisations the two runs share."""
    per_now = _per_realization(now, mode, window)
    per_ahead = _per_realization(ahead, mode, window)
    if per_now is None or per_ahead is None:
        return None
    return sample_estimate([a - b for a, b in zip(per_now, per_ahead)
                            if a is not None and b is not None])


def ahead_wins(ahead, now, modes):
    """True when preparing ahead has the lower loss for every mode beyond 2 standard errors
    (any positive difference where there is no error, one realisation)."""
    for mode in modes:
        e = switch_gain(ahead, now, mode)
        if e is None or not e.value > 2 * (e.se or 0.0):
            return False
    return True


def _rate(record, mode):
    values = [v for v in record.get("rates", {}).get(mode, {}).get("whole", []) if v is not None]
    return sample_estimate(values) if values else None


def _ms(slot):
    return f"{slot * 1e3:g}"


def same_losses(ahead, now, modes):
    """True when both runs gave every mode the same loss in every realisation (the naive switch
    served the right UE throughout)."""
    return all(_per_realization(ahead, m) is not None
               and _per_realization(ahead, m) == _per_realization(now, m) for m in modes)


def win_sentence(records, K, modes):
    """Where preparing ahead beats the naive switch for one K, in words: the slot lengths where
    it wins for every mode, those where the two runs are identical (t_d a whole number of
    schedule cycles K slot, so the UE scheduled t_d ago is the receiving one), and the rest."""
    points = pairs(records, K)
    if not points:
        return None
    wins = [s for s, a, n in points if ahead_wins(a, n, modes)]
    same = [s for s, a, n in points if s not in wins and same_losses(a, n, modes)]
    rest = [s for s, _, _ in points if s not in wins and s not in same]

    def ms(slots):
        return ", ".join(_ms(s) for s in slots) + " ms"
    parts = []
    if wins:
        where = "every slot length of the study" if len(wins) == len(points) else ms(wins)
        parts.append(f"preparing the setting ahead has the lower system loss for every mode at "
                     f"{where}")
    if same:
        parts.append(f"the two are identical at {ms(same)}, where t_d is a whole number of "
                     f"schedule cycles (K x slot) and the naive switch serves the receiving UE")
    if rest:
        parts.append(f"neither wins for every mode at {ms(rest)}")
    return f"K = {K}: " + "; ".join(parts) + "."


def switch_lines(study, records, figure_path, base, modes=None):
    """The TDMA section's figure (next to the study's, ``tdma-switch.png``: ahead against the
    naive switch for every K > 1), tables and sentences; [] for a study without a
    ``switch_ahead`` axis. The tables are for the scenario's K = 4 (or the study's first K):
    per slot length, the system loss of a few modes with the setting prepared ahead and with
    the naive switch, the sum rate, and each UE's loss."""
    if "switch_ahead" not in study.axes or "slot" not in study.axes:
        return []
    modes = list(modes or study.modes)
    Ks = sorted({r["params"].get("K") for r in records if r["params"].get("K") is not None})
    if not Ks:
        return []
    figure = Path(figure_path).with_name(f"{study.name}-switch.png")
    panels = {k: pairs(records, k) for k in Ks if k > 1 and pairs(records, k)}
    figure_lines = []
    if panels and all("rates" in r for rows in panels.values() for row in rows for r in row[1:]):
        plot_switch(panels, figure)
        figure_lines = [f"![{study.name}: ahead against the naive switch]"
                        f"({figure.relative_to(base).as_posix()})", ""]
    K = 4 if 4 in Ks else Ks[0]
    table_modes = [m for m in TABLE_MODES if m in modes]
    header = (["slot (ms)"] + [f"{m}: ahead / naive switch (dB)" for m in table_modes]
              + [f"sum rate {m}: ahead / naive switch (bit/s/Hz)" for m in RATE_MODES[1:]]
              + ["sum rate ideal (bit/s/Hz)"])
    rows = []
    for slot, ahead, now in pairs(records, K):
        row = [_ms(slot)]
        for m in table_modes:
            row.append(f"{format_estimate(point_estimate(ahead, m, 'whole'), _fmt)} / "
                       f"{format_estimate(point_estimate(now, m, 'whole'), _fmt)}")
        for m in RATE_MODES[1:]:
            row.append(f"{format_estimate(_rate(ahead, m), _fmt)} / "
                       f"{format_estimate(_rate(now, m), _fmt)}")
        row.append(format_estimate(_rate(ahead, "ideal"), _fmt))
        rows.append(row)
    lines = figure_lines + [
        f"**System loss (`whole` window) and sum rate, K = {K}**, mean ± standard error over "
        "the realisations", "", markdown_table(header, rows), ""]
    lines += ue_lines(records, K, "opa" if "opa" in modes else modes[0])
    sentences = [win_sentence(records, k, modes) for k in Ks]
    lines += [s for s in sentences if s] + [""]
    return lines



def ue_lines(records, K, mode):
    """Each UE's loss over its own slots (windows ``ue-k``) of one mode, per slot length, with
    the setting prepared ahead and with the naive switch."""
    windows = [f"ue-{k}" for k in range(1, K + 1)]
    rows = []
    for slot, ahead, now in pairs(records, K):
        rows.append([_ms(slot)] + [
            f"{format_estimate(point_estimate(ahead, mode, w), _fmt)} / "
            f"{format_estimate(point_estimate(now, mode, w), _fmt)}" for w in windows])
    header = ["slot (ms)"] + [f"UE {k} (dB)" for k in range(1, K + 1)]
    return [f"**Loss of each UE over its own slots, {mode}, K = {K}**: ahead / naive switch",
            "", markdown_table(header, rows), ""]
