"""The results report (``ris-cosim report``).

:func:`run_report` runs every shipped study (resuming what is already in the output folder),
the delay analysis, and writes one Markdown file that puts, for each figure
and table of the paper, the paper's value next to ours under both profiles, with the reference
predictors' rows beside them.
"""

import json
import math
import re
import time
from pathlib import Path

import numpy as np

from ..physics.datafiles import read_json, read_text
from .estimates import (crossover, extreme_estimate, format_estimate, independent_seeds,
                        markdown_table, mean_estimate, paired_difference, peak_estimate,
                        point_estimate)
from .delay_analysis import run_analysis
from .files import atomic_write
from .cross_check import cross_check_markdown
from .bits_report import quantisation_lines
from .gap_report import GAP_FIGURE, gap_markdown
from .paper_figures import car_section, drone_section, prediction_section
from .scenarios import available_scenarios, load_profiles, load_scenario
from .sweep.execute import run_sweep
from .sweep.store import check_replaces_same_run, warn
from .sweep.study import MAX_POINTS, available_studies, load_study
from .tdma_report import switch_lines

PAPER_MODES = ("naive", "ops", "opa")
ROUNDING_DB = 1e-12     # losses this close are equal up to rounding (a tie, not a winner)
REPORT_ORDER = ("noise", "duration", "tm", "td", "tdhat", "cars", "drone", "gauss-markov", "goal", "ue1-goal",
                "q-sensitivity")


# --- selecting points -------------------------------------------------------------------------

def _matches(value, cond):
    if isinstance(cond, dict):
        ok = True
        if "min" in cond:
            ok &= value >= cond["min"] - 1e-12
        if "max" in cond:
            ok &= value <= cond["max"] + 1e-12
        if "in" in cond:
            ok &= value in cond["in"]
        return ok
    if isinstance(cond, float) or isinstance(value, float):
        return math.isclose(value, cond, rel_tol=1e-9, abs_tol=1e-12)
    return value == cond


def select(records, where):
    """Records whose parameters satisfy ``where``: name -> value, or {"min", "max", "in"}."""
    return [r for r in records if all(k in r["params"] and _matches(r["params"][k], c)
                                      for k, c in (where or {}).items())]


def reduce_losses(records, mode, window, how="mean"):
    """One :class:`~ris_predictive_control.cosim.estimates.Estimate` from the selected records:
    the mean / max / min of a window's loss over the points, or ``peak`` (the largest loss over
    time, averaged over one fix period: :func:`~ris_predictive_control.cosim.losses.peak_losses`;
    the mean over the records if several). None if no record has the number."""
    if how == "peak":
        peaks = [peak_estimate(r, mode) for r in records]
        estimates = [p[0] for p in peaks if p is not None]
        how = "mean"
    else:
        estimates = [point_estimate(r, mode, window) for r in records]
    if how == "mean":
        return mean_estimate(estimates, independent_seeds(records))
    return extreme_estimate(estimates, how)


def fmt(value):
    """A loss in dB for a table: 3 significant decimals, scientific when tiny."""
    if value is None:
        return "-"
    if value != 0 and abs(value) < 0.01:
        return f"{value:.2g}"
    return f"{value:.3f}" if abs(value) < 10 else f"{value:.2f}"


# --- the paper comparison ---------------------------------------------------------------------

def study_profiles(study):
    """The profiles a study compares: its ``profile`` axis, else its one profile (or "")."""
    return study.axes.get("profile") or [study.parameters.get("profile", "")]


def _by_profile(study, records):
    """(profile, its records) for each of :func:`study_profiles`."""
    for prof in study_profiles(study):
        yield prof, [r for r in records if r["params"].get("profile", prof) == prof]


def check_rows(study, records):
    """Evaluate the study's ``paper`` entries.

    Returns a list of dicts: ``label``, ``window``, ``columns`` (the profile values, or [""]),
    and ``rows``: [(mode, paper text, {column: our value})].
    """
    profiles = study_profiles(study)
    out = []
    for check in study.paper:
        window = check.get("window", study.plot.get("window", "whole"))
        how = check.get("reduce", "mean")
        paper = check.get("paper", {})
        rows = []
        for mode in study.modes:
            ours = {}
            for prof in profiles:
                where = dict(check.get("where", {}))
                if "profile" in study.axes:
                    where["profile"] = prof
                ours[prof] = reduce_losses(select(records, where), mode, window, how)
            rows.append((mode, paper.get(mode, ""), ours))
        out.append({"label": check["label"], "window": window, "reduce": how,
                    "columns": profiles, "rows": rows})
    return out


def crossing_lines(study, records):
    """Markdown lines: for each of the study's ``crossings``, per profile, the x where ``mode``
    starts to lose more than ``other`` (interpolated between the grid points, in log x on a log
    axis) and the two grid points around it, with the paired difference and its standard
    error."""
    lines = []
    x, window = study.plot.get("x"), study.plot.get("window", "whole")
    log = study.plot.get("xscale") == "log"
    for c in study.crossings:
        mode, other = c["mode"], c["other"]
        parts = []
        for prof, mine in _by_profile(study, records):
            recs = sorted((r for r in mine if x in r["params"]), key=lambda r: r["params"][x])
            pairs = [(r, point_estimate(r, mode, window), point_estimate(r, other, window))
                     for r in recs]
            pairs = [(r, a, b) for r, a, b in pairs if a is not None and b is not None]
            xs = np.array([r["params"][x] for r, _, _ in pairs], float)
            diffs = [paired_difference(r, mode, other, window) for r, _, _ in pairs]
            signs = " ".join(_sign(d) for d in diffs)
            at = crossover(np.log10(xs) if log else xs, [a.value for _, a, _ in pairs],
                           [b.value for _, _, b in pairs])
            where = f"{prof or 'ours'}: "
            if diffs and diffs[0] is not None and diffs[0].value >= 0:
                where += f"already at the first grid point, {x} = {xs[0]:.3g}"
            elif at is None:
                where += "never on the grid"
            else:
                at = 10 ** at if log else at
                i = int(np.searchsorted(xs, at))
                where += (f"{x} = {at:.2g} (between {xs[i - 1]:.3g}, where {mode} - {other} = "
                          f"{format_estimate(diffs[i - 1], fmt)} dB, and {xs[i]:.3g}, "
                          f"{format_estimate(diffs[i], fmt)} dB)")
            parts.append(f"{where}; the sign of {mode} - {other} at each {x}: {signs}")
        lines += [f"**Where {mode} starts to lose more than {other}** (`{window}` window; "
                  f"paper: {c.get('paper') or '-'}; signs: + more, - less, ~ within two "
                  "standard errors): " + "; ".join(parts) + ".", ""]
    return lines


def _sign(d):
    if d is None:
        return "?"
    if abs(d.value) <= ROUNDING_DB or (d.se is not None and abs(d.value) <= 2 * d.se):
        return "~"
    return "+" if d.value > 0 else "-"


def _value_text(v):
    return f"{v:.3g}" if isinstance(v, float) else str(v)


def lowest_scheme_lines(study, records, modes=PAPER_MODES):
    """Markdown: for a surface study, per profile, which of the paper's schemes has the lowest
    loss at each grid point (rows: the plot's y, columns: its x); a point where the lowest two
    differ by less than two standard errors of their paired difference is marked ``~``."""
    if study.plot["kind"] != "surface":
        return []
    xn, yn, window = study.plot["x"], study.plot["y"], study.plot.get("window", "whole")
    lines = []
    for prof, recs in _by_profile(study, records):
        index = {(r["params"][xn], r["params"][yn]): r for r in recs}
        xs, ys = sorted({k[0] for k in index}), sorted({k[1] for k in index})
        rows = []
        for y in ys:
            row = [f"{yn} = {_value_text(y)}"]
            for x in xs:
                r = index.get((x, y))
                vals = {m: r["losses_db"][m].get(window) for m in modes} if r else {}
                vals = {m: v for m, v in vals.items() if v is not None}
                if len(vals) < 2:
                    row.append("-")
                    continue
                first, second = sorted(vals, key=vals.get)[:2]
                d = paired_difference(r, second, first, window)
                close = d is not None and (abs(d.value) <= ROUNDING_DB or (
                    d.se is not None and d.value <= 2 * d.se))
                row.append(first + (" ~" if close else ""))
            rows.append(row)
        lines += [f"**Lowest of {', '.join(modes)}{f', {prof}' if prof else ''}** (`{window}` "
                  f"window; ~: the next one is within two standard errors, or equal up to "
                  f"rounding)", "",
                  markdown_table([""] + [f"{xn} = {_value_text(x)}" for x in xs], rows), ""]
    return lines


def margin_lines(study, records, reference="ops"):
    """Markdown: for a surface study, each mode's largest and smallest loss minus
    ``reference``'s over the grid (paired, with its standard error) and where, per profile."""
    if study.plot["kind"] != "surface" or reference not in study.modes:
        return []
    window = study.plot.get("window", "whole")
    axes = [a for a in study.axes if a != "profile"]
    rows = []
    for prof, recs in _by_profile(study, records):
        for mode in (m for m in study.modes if m != reference):
            diffs = [(paired_difference(r, mode, reference, window), r) for r in recs]
            diffs = [(d, r) for d, r in diffs if d is not None]
            if not diffs:
                continue
            (hi, r_hi), (lo, r_lo) = (max(diffs, key=lambda v: v[0].value),
                                      min(diffs, key=lambda v: v[0].value))
            where = [", ".join(f"{a} = {_value_text(r['params'][a])}" for a in axes)
                     for r in (r_hi, r_lo)]
            rows.append([prof, mode, format_estimate(hi, fmt), where[0],
                         format_estimate(lo, fmt), where[1]])
    return [f"**Loss minus {reference}'s** (`{window}` window, dB; paired over the same "
            "realisations)", "",
            markdown_table(["profile", "mode", "largest", "at", "smallest", "at"], rows), ""]


def goal_rows(records, tolerance=0.05, candidate="adaptive", window="whole",
              others=("naive", "ops", "opa", "kf-cv", "kf-ca")):
    """Per point: best of ``others`` vs ``candidate`` (and imm); ``ok`` when within tolerance."""
    rows = []
    for r in records:
        L = r["losses_db"]
        vals = {m: L[m].get(window) for m in others if m in L and L[m].get(window) is not None}
        if not vals or candidate not in L:
            continue
        best_mode = min(vals, key=vals.get)
        cand = L[candidate].get(window)
        paired = paired_difference(r, candidate, best_mode, window)
        se = paired.se if paired is not None else None
        rows.append({"params": r["params"], "scenario": r["scenario"], "best_mode": best_mode,
                     "best": vals[best_mode], "candidate": cand,
                     "imm": L.get("imm", {}).get(window),
                     "margin": None if cand is None else cand - vals[best_mode], "se": se,
                     "realizations": r["realizations"], "record": r, "window": window,
                     "candidate_mode": candidate,
                     "ok": cand is not None and cand <= vals[best_mode] + tolerance})
    return rows


def _cell(record, mode, window):
    """One record's loss as a table cell, mean ± standard error."""
    return format_estimate(point_estimate(record, mode, window), fmt)


def study_markdown(study, records, figure_path, base):
    """The Markdown section of one study."""
    lines = [f"## {study.figure or study.name}: {study.name}", "", study.description, ""]
    pts = len(records)
    real = sorted({r["realizations"] for r in records})
    wall = sum(r["wall_s"] for r in records)
    lines += [f"{pts} grid points, {'/'.join(map(str, real))} realisation(s) each, "
              f"{wall:.0f} s of run time (sum over points); study file "
              f"`cosim/studies/{study.name}.json`.", ""]
    lines += [f"![{study.name}]({Path(figure_path).relative_to(base).as_posix()})", ""]
    for c in check_rows(study, records):
        lines += [f"**{c['label']}** ({c['reduce']}, `{c['window']}` window, dB)", ""]
        header = ["mode", "paper"] + [f"ours, {p}" if p else "ours" for p in c["columns"]]
        rows = []
        for mode, paper, ours in c["rows"]:
            name = mode if mode in PAPER_MODES else f"{mode} (reference)"
            rows.append([name, paper or "-"] + [format_estimate(ours[p], fmt)
                                                for p in c["columns"]])
        lines += [markdown_table(header, rows), ""]
    lines += switch_lines(study, records, figure_path, base)
    lines += crossing_lines(study, records)
    lines += lowest_scheme_lines(study, records) + margin_lines(study, records)
    lines += quantisation_lines(study, records, fmt)
    if study.notes:
        lines += [study.notes, ""]
    return "\n".join(lines)


def goal_summary(results, tolerance=0.05):
    """Markdown table: for every study, how often the adaptive mode meets the goal."""
    lines = ["The same check over every study (each in its plot's window):", "",
             "| study | window | within 0.05 dB | within 0.05 dB + 2 se | worst margin (dB) | at | best there |",
             "|---|---|---|---|---|---|---|"]
    for name, res in results.items():
        if any(a.startswith("kalman.") for a in res.study.axes):
            continue                      # the predictors themselves change along the grid
        window = res.study.plot.get("window", "whole")
        rows = [r for r in goal_rows(res.records, tolerance, window=window) if r["margin"] is not None]
        if not rows:
            continue
        sig = sum(r["ok"] or (r["se"] is not None and r["margin"] <= tolerance + 2 * r["se"])
                  for r in rows)
        worst = max(rows, key=lambda r: r["margin"])
        where = ", ".join(f"{k} = {v:.3g}" if isinstance(v, float) else f"{k} = {v}"
                          for k, v in worst["params"].items() if k in res.study.axes)
        lines.append(f"| {name} | {window} | {sum(r['ok'] for r in rows)} / {len(rows)} | "
                     f"{sig} / {len(rows)} | {worst['margin']:+.3f} | {where} | {worst['best_mode']} |")
    return "\n".join(lines + [""])


def goal_markdown(rows, ue1_rows, tolerance=0.05):
    """The Markdown of the goal check (adaptive vs the best of the others at every point)."""
    lines = ["## Reference predictors: the goal", "",
             f"Goal: one mode within {tolerance} dB of the best of naive, OPS, OPA, KF-CV and KF-CA "
             "at every point; on UE1 (`paper-fit`) <= 1.0 dB at sigma_n = 0.5 m and <= 3.0 dB at "
             "1 m. `margin` = adaptive - best (negative: adaptive is better); `se` = standard "
             "error of the paired per-realisation difference, so a margin within 0.05 + 2 se is "
             "not significantly worse than the goal.", ""]
    if rows:
        table = []
        for r in rows:
            p = r["params"]
            table.append([r["scenario"], p.get("profile", ""), f"{p.get('sigma_n', float('nan')):.3g}",
                          r["realizations"],
                          f"{r['best_mode']} {_cell(r['record'], r['best_mode'], r['window'])}",
                          _cell(r["record"], "imm", r["window"]),
                          _cell(r["record"], r["candidate_mode"], r["window"]),
                          f"{r['margin']:+.3f}" if r["margin"] is not None else "-",
                          "-" if r["se"] is None else f"{r['se']:.3f}",
                          "yes" if r["ok"] else "**no**"])
        n_ok = sum(r["ok"] for r in rows)
        worst = max(rows, key=lambda r: r["margin"] if r["margin"] is not None else -1e9)
        lines += [f"Adaptive within {tolerance} dB at {n_ok} of {len(rows)} points; worst margin "
                  f"{worst['margin']:+.3f} dB ({worst['scenario']}, sigma_n = "
                  f"{worst['params'].get('sigma_n')} m).", ""]
        n_sig = sum(r["ok"] or (r["se"] is not None and r["margin"] <= tolerance + 2 * r["se"])
                    for r in rows)
        lines += [f"Within {tolerance} dB + 2 se at {n_sig} of {len(rows)} points.", ""]
        lines += [markdown_table(["scenario", "profile", "sigma_n (m)", "realisations",
                             "best of others (dB)", "imm", "adaptive", "margin", "se", "within"],
                            table), ""]
    if ue1_rows:
        lines += ["UE1 (`paper-fit`, whole window):", ""]
        lines += [markdown_table(["sigma_n (m)", "realisations", "ops", "kf-cv", "kf-ca", "imm",
                             "adaptive", "target"],
                            [[r["params"]["sigma_n"], r["realizations"],
                              *[_cell(r, m, "whole") for m in
                                ("ops", "kf-cv", "kf-ca", "imm", "adaptive")],
                              "<= 1.0" if r["params"]["sigma_n"] <= 0.5 else "<= 3.0"]
                             for r in ue1_rows]), ""]
    return "\n".join(lines)


# --- the whole report -------------------------------------------------------------------------

def profile_lines():
    """Markdown table: per shipped scenario and profile, its power model, reflection and
    duration, and what the profile changes against the scenario as printed (``as-printed``):
    the geometry (the trajectory), the duration, the power model, the reflection."""
    rows = []
    for name in available_scenarios():
        printed = load_scenario(name, profile="as-printed")
        for prof in load_profiles():
            sc = load_scenario(name, profile=prof)
            changes = [what for what, differs in (
                ("geometry", sc.trajectory != printed.trajectory),
                ("duration", sc.config.duration != printed.config.duration),
                ("power model", sc.config.power != printed.config.power),
                ("reflection", sc.config.reflection != printed.config.reflection)) if differs]
            rows.append([name, prof, sc.config.power, sc.config.reflection,
                         f"{sc.config.duration:g} s",
                         "(as printed)" if prof == "as-printed" else ", ".join(changes) or
                         "nothing"])
    return markdown_table(["scenario", "profile", "power", "reflection", "duration",
                      "changes against as-printed"], rows)


def report_studies():
    """Shipped studies in report order (the paper's figure order, then the extra ones)."""
    names = available_studies()
    return [n for n in REPORT_ORDER if n in names] + [n for n in names if n not in REPORT_ORDER]


def markdown_path(out_dir):
    """``docs/results`` -> ``docs/results.md``: the report sits beside its folder."""
    out_dir = Path(out_dir)
    if out_dir.name in ("", ".", ".."):
        raise ValueError(f"--out must name a folder (the report is written beside it as "
                         f"<folder>.md), got {str(out_dir)!r}")
    return out_dir.parent / f"{out_dir.name}.md"


# --- which run made a report ------------------------------------------------------------------
# The report's first line records the kind of run that made it, so that a later run can tell
# whether it would replace it by something else.

KIND_MARK = "<!-- ris-cosim report "
_STUDY_HEADING = re.compile(r"^## .*: ([A-Za-z0-9][A-Za-z0-9._-]*)$", re.M)


def report_kind(quick, engine, studies):
    """The kind of run a report comes from: quick or not, the engine and the studies."""
    return {"quick": bool(quick), "engine": engine, "studies": sorted(studies)}


def _legacy_kind(text):
    """The kind of a report written before its first line recorded it, from its header."""
    made = re.search(r"^Generated by `ris-cosim report[^`]*`.*?\(engine `([^`]+)`\)", text, re.M)
    if made is None:
        return None
    names = set(available_studies())
    studies = [n for n in _STUDY_HEADING.findall(text) if n in names]
    return report_kind("--quick" in made.group(0), made.group(1), studies)


def stored_kind(md_path):
    """The kind of the report at ``md_path``: a dict, None if it is not a ``ris-cosim report``
    (or cannot be read), or False if there is no file."""
    if not md_path.exists():
        return False
    try:
        text = read_text(md_path, "report")
    except ValueError:                  # not UTF-8 text, not a regular file: not ours
        return None
    first = text.split("\n", 1)[0]
    if first.startswith(KIND_MARK) and first.endswith("-->"):
        try:
            kind = json.loads(first[len(KIND_MARK):-3])
            return report_kind(kind["quick"], kind["engine"], kind["studies"])
        except (ValueError, KeyError, TypeError):
            return None
    return _legacy_kind(text)


def describe_kind(kind):
    """"a full report (engine batch, 10 studies)" and the like."""
    n = len(kind["studies"])
    return (f"a {'quick' if kind['quick'] else 'full'} report (engine {kind['engine']}, "
            f"{n} {'study' if n == 1 else 'studies'})")


def check_replaces_same_kind(md_path, kind, force=False):
    """Refuse (ValueError) to replace a full report by one of another kind: a ``--quick`` one,
    another engine, or fewer studies. A quick report is replaced freely (it is a smoke test);
    ``force`` replaces anything, saying so."""
    if md_path.is_dir():
        raise ValueError(f"cannot write the report {md_path}: it is a folder")
    old = stored_kind(md_path)
    if old is False:
        return
    if old is not None and (old["quick"] or (
            not kind["quick"] and old["engine"] == kind["engine"]
            and set(old["studies"]) <= set(kind["studies"]))):
        return
    what = describe_kind(old) if old else "a file that is not a report of ris-cosim"
    if force:
        warn(f"replacing {md_path}, {what}, by {describe_kind(kind)} (--force)")
        return
    refresh = old and old["engine"] != kind["engine"] and not kind["quick"]
    hint = f"run with --engine {old['engine']} to refresh it, " if refresh else "pass "
    raise ValueError(f"{md_path} holds {what}; this run would replace it by "
                     f"{describe_kind(kind)}: {hint}--force to replace it, or choose another "
                     "--out")


def command_line(out_dir, quick, engine, studies):
    """The ``ris-cosim report`` command that makes (or refreshes) this report."""
    options = [f"--out {Path(out_dir).as_posix()}"] + (["--quick"] if quick else [])
    options += [f"--engine {engine}"] if engine != "reference" else []
    options += [f"--studies {','.join(studies)}"] if studies else []
    return "ris-cosim report " + " ".join(options)


def run_report(out_dir, quick=False, engine="reference", workers=2, scheduler=None, studies=None,
               progress=False, md_path=None, force=False, max_points=MAX_POINTS):
    """Run (or resume) every study and the delay analysis; write the Markdown report.

    Parameters
    ----------
    out_dir : path
        Folder for the studies' results (one sub-folder each) and the figures.
    quick : bool
        Use the studies' ``quick`` variants (small grids, few realisations, short runs).
    engine, workers, scheduler, progress
        As :func:`~ris_predictive_control.cosim.sweep.execute.run_sweep`.
    studies : list of str, optional
        Only these studies (default: all shipped).
    md_path : path, optional
        Default: :func:`markdown_path` of ``out_dir``.
    force : bool
        Replace a full report (and its studies' results) by one of another kind: ``quick``,
        another engine, or fewer studies (refused otherwise, before anything runs).
    max_points : int or None
        Largest study grid run (see :func:`~ris_predictive_control.cosim.sweep.study.load_study`).

    Returns
    -------
    Path
        The Markdown file written.
    """
    start = time.perf_counter()
    out_dir = Path(out_dir)
    md_path = Path(md_path) if md_path else markdown_path(out_dir)
    names = studies or report_studies()
    kind = report_kind(quick, engine, names)
    check_replaces_same_kind(md_path, kind, force)
    loaded = {name: load_study(name, quick=quick, max_points=max_points) for name in names}
    if not force:                       # refuse before anything runs, not at the 7th study
        for name, study in loaded.items():
            check_replaces_same_run(out_dir / name, study, engine)
    sections, results, timings = [], {}, {}
    figures = out_dir / "figures"
    figures.mkdir(parents=True, exist_ok=True)
    before = {"noise": lambda: prediction_section(figures, md_path.parent, engine, quick),
              "cars": lambda: car_section(figures, md_path.parent),
              "drone": lambda: drone_section(figures, md_path.parent)}
    for name, study in loaded.items():
        if name in before:
            sections.append(before[name]())
        t0 = time.perf_counter()
        res = run_sweep(study, out_dir / name, engine=engine, workers=workers,
                        scheduler=scheduler, progress=progress, force=force)
        timings[name] = (time.perf_counter() - t0, res.ran, res.skipped)
        results[name] = res
        if study.figure != GAP_FIGURE:
            sections.append(study_markdown(study, res.records, res.files["plot"], md_path.parent))
    sections += [text for text in (gap_markdown(results), cross_check_markdown(results)) if text]
    delay = run_analysis(out_dir / "delay-analysis")
    goal = []
    for name in ("goal", "noise"):
        if name in results:
            recs = [r for r in results[name].records if r["params"].get("profile", "paper-fit")
                    == "paper-fit" or name == "goal"]
            goal += goal_rows(recs)
    ue1 = results["ue1-goal"].records if "ue1-goal" in results else []
    total = time.perf_counter() - start
    point_s = sum(r["wall_s"] for res in results.values() for r in res.records)
    head = [
        KIND_MARK + json.dumps(kind) + " -->",
        "# Results: the paper's figures and tables, reproduced", "",
        f"Generated by `{command_line(out_dir, quick, engine, studies)}` "
        f"(engine `{engine}`) in {total:.0f} s"
        f"{' (QUICK: reduced grids and realisations, not the published set-up)' if quick else ''}.",
        "Each study is a data file in `cosim/studies/`; the numbers below are read from "
        "`<study>/points.jsonl`. A stochastic number is given as mean ± one standard error over "
        "its realisations (sample standard deviation / sqrt(R)); a number that averages several "
        "grid points combines their errors as independent (sqrt(sum se^2) / n), or, where the "
        "points share realisations, takes their mean error (an upper bound). A number without "
        "± comes from one realisation: exact where the run is noise-free and deterministic "
        "(the study says so), otherwise a quick run without an error estimate.", "",
        "Profiles (docs/physics.md section 9): `paper-fit` is the set-up that reproduces the "
        "published UE1 numbers, `as-printed` the scenario as printed. What each changes, per "
        "scenario:", "", profile_lines(), "",
        "Modes marked (reference) are not in the paper: "
        "Kalman filters (`controller/kalman.py`, see docs/studies.md for the Q rule).", "",
        "Known differences (docs/physics.md sections 9, 10): the high-noise plateau (paper 17.8 dB, ours about "
        "28 dB under `paper-fit`) is not reproduced; the UE2 car profiles are physical surrogates "
        "of the unpublished measurements and UE3 is a synthetic stand-in for TII flight 18a, so "
        "their numbers can only agree in trend; `as-printed` UE1 moves along the RIS normal and "
        "loses far less than the paper reports.", "",
        "Run time per study (s, points run / reused): " + ", ".join(
            f"{n} {t:.0f} ({ran}/{skip})" for n, (t, ran, skip) in timings.items())
        + f". The points' own run times add up to {point_s:.0f} s (with {workers} worker(s) the "
        f"wall time of a fresh run is about {point_s / max(1, workers):.0f} s plus the plots).", "",
    ]
    body = sections + [goal_markdown(goal, ue1) + "\n" + goal_summary(results),
                       delay_markdown(delay, md_path.parent)]
    text = "\n".join(head) + "\n" + "\n\n".join(body) + "\n"
    md_path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write(md_path, lambda f: f.write(text))
    return md_path


def delay_markdown(delay, base):
    """The Markdown section of the delay analysis (figures and table)."""
    lines = ["## Delay analysis: the predictors as filters", "",
             "Naive, OPS and OPA are FIR extrapolators on the fixes; the Kalman filters are "
             "represented by their steady-state transfer functions (`cosim/delay_analysis.py`, "
             "`ris-cosim delay-analysis`). Noise gain = output std / fix noise std.", ""]
    for fig in delay["figures"]:
        lines += [f"![delay analysis]({Path(fig).relative_to(base).as_posix()})", ""]
    lines += [Path(delay["table_md"]).read_text(), ""]
    return "\n".join(lines)


def load_results(path):
    """Records of a study's ``results.json``."""
    return read_json(path, "study results")["points"]
