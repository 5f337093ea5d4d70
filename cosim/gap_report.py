"""The factor-2 investigation of the results report: why UE2-UE4 lose about half the paper's
dB under `paper-fit` while UE1 reproduces.

Each hypothesis is a study file ``cosim/studies/gap-*.json`` (figure "factor-2 gap") over the
four scenarios; this module puts their numbers in one table beside the paper's, with two rows
derived from the baseline study (the settled window, and the loss in amplitude dB, which is
exactly twice the power dB), and says which set-up, if any, reproduces every scenario.
"""

from .estimates import Estimate, format_estimate, markdown_table, point_estimate

GAP_FIGURE = "factor-2 gap"
# (scenario, window, modes) of the table's columns, and the paper's values
COLUMNS = [("ue1", "whole", ("naive",)), ("ue4", "whole", ("naive",)),
           ("ue2-diesel", "7-11 s", ("naive", "opa", "ops")),
           ("ue2-electric", "7-11 s", ("naive", "opa", "ops"))]
PAPER = {("ue1", "naive"): 4.3, ("ue4", "naive"): 10.0, ("ue2-diesel", "naive"): 6.32,
         ("ue2-diesel", "opa"): 0.35, ("ue2-diesel", "ops"): 0.14,
         ("ue2-electric", "naive"): 7.39, ("ue2-electric", "opa"): 0.60,
         ("ue2-electric", "ops"): 0.15}
# "reproduces" = every naive value within this fraction of the paper's
TOLERANCE = 0.15


def _variants(study, records):
    """[(label, {scenario: record})]: one per value of the study's axes other than the
    scenario."""
    others = [a for a in study.axes if a != "scenario"]
    groups = {}
    for r in records:
        key = tuple(r["params"][a] for a in others)
        groups.setdefault(key, {})[r["scenario"]] = r
    return [(", ".join(f"{a} = {v}" for a, v in zip(others, key)), recs)
            for key, recs in groups.items()]


def _cells(by_scenario, window_of=None, scale=1.0):
    """{(scenario, mode): Estimate} of one variant (``window_of``: scenario -> window)."""
    cells = {}
    for scenario, window, modes in COLUMNS:
        rec = by_scenario.get(scenario)
        for mode in modes:
            e = point_estimate(rec, mode, (window_of or {}).get(scenario, window)) if rec else None
            if e is not None and scale != 1.0:
                e = Estimate(scale * e.value, None if e.se is None else scale * e.se,
                             e.realizations)
            cells[(scenario, mode)] = e
    return cells


def reproduces(cells, scenarios=None):
    """True when every naive value (of ``scenarios``, default all) is within
    :data:`TOLERANCE` of the paper's."""
    naive = [(cells.get((s, "naive")), PAPER[(s, "naive")]) for s, _, _ in COLUMNS
             if scenarios is None or s in scenarios]
    return all(e is not None and abs(e.value - p) <= TOLERANCE * p for e, p in naive)


def gap_rows(results):
    """[(hypothesis, {(scenario, mode): Estimate})] of the ``gap-*`` studies (``results``:
    name -> sweep result), the derived rows after the baseline's."""
    rows = []
    for name, res in results.items():
        if res.study.figure != GAP_FIGURE:
            continue
        what = res.study.description.split(": ", 1)[-1]
        for label, by_scenario in _variants(res.study, res.records):
            rows.append((f"{what}{f' ({label})' if label else ''} [`{name}`]",
                         _cells(by_scenario)))
            if name == "gap-baseline":
                rows.append(("the settled window instead of the whole run or 7-11 s "
                             "[from `gap-baseline`]",
                             _cells(by_scenario, {s: "settled" for s, _, _ in COLUMNS})))
                rows.append(("amplitude dB: 20 log10 of the printed power (exactly twice its "
                             "power dB) [from `gap-baseline`]", _cells(by_scenario, scale=2.0)))
    return rows


def gap_markdown(results):
    """The report's section on the factor-2 gap (empty if no gap study ran)."""
    rows = gap_rows(results)
    if not rows:
        return ""
    header = ["hypothesis"] + [f"{s} {m}" for s, _, modes in COLUMNS for m in modes] + \
             ["all within 15 %"]
    paper = ["the paper"] + [f"{PAPER[(s, m)]:g}" for s, _, modes in COLUMNS for m in modes] + \
            ["-"]
    table = [paper] + [[label] + [format_estimate(cells.get((s, m)), lambda v: f"{v:.3g}")
                                  for s, _, modes in COLUMNS for m in modes]
                       + ["yes" if reproduces(cells) else "no"] for label, cells in rows]
    winners = [label for label, cells in rows if reproduces(cells)]
    verdict = (f"Set-ups that reproduce every scenario's naive loss within 15 %: "
               f"{'; '.join(winners)}." if winners else
               "No tested set-up reproduces UE1 and UE2-UE4 together (no row has every naive "
               "value within 15 % of the paper's), so `paper-fit` is left as it is.")
    others = [s for s, _, _ in COLUMNS if s != "ue1"]
    partial = [f"{label.split(' [')[0]} (UE1 naive {cells[('ue1', 'naive')].value:.3g} dB "
               f"against {PAPER[('ue1', 'naive')]:g})" for label, cells in rows
               if reproduces(cells, others) and not reproduces(cells)
               and cells.get(("ue1", "naive")) is not None]
    if partial:
        verdict += (" Rows that bring UE2-UE4 within 15 % of the paper but then miss UE1: "
                    + "; ".join(partial) + ". The paper's UE2-UE4 numbers are matched by set-ups "
                    "that about double our losses there, but each then doubles UE1's too.")
    return "\n".join([
        "## The factor-2 gap on UE2-UE4", "",
        "Under `paper-fit` UE1 reproduces the paper, but UE2-UE4 lose about half the paper's "
        "dB. Each hypothesis below is one study file in `cosim/studies/` (`gap-*`, `paper-fit`, "
        "the scenarios' own noise, delay and realisations); columns: naive (and, for the cars, "
        "OPA and OPS as the paper's table orders them) in the window the paper reports: UE1 "
        "and UE4 the whole run, UE2 7-11 s. UE1 runs noise-free (one exact realisation); the "
        "others give mean ± se.", "", markdown_table(header, table), "", verdict, "",
        "Not tested by a study: the element spacing and the RIS size beyond 15 and 60 (the "
        "paper gives D = lambda/2 and M = N = 30, used here); the time step of the Gauss-Markov "
        "recursion (the paper gives the recursion with T = 1 ms, the step used); averaging the powers linearly before "
        "taking dB instead of averaging the dB (with the ideal power nearly constant over a "
        "window, the dB of a mean power is at least the mean of the dB, so linear averaging "
        "can only lower a loss, not double it).", ""])
