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
from .delay_analysis import run_analysis
from .files import atomic_write
from .sweep.execute import run_sweep
from .sweep.store import check_replaces_same_run, warn
from .sweep.study import MAX_POINTS, available_studies, load_study

PAPER_MODES = ("naive", "ops", "opa")
REPORT_ORDER = ("noise", "tm", "td", "tdhat", "cars", "drone", "gauss-markov", "goal", "ue1-goal",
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
    """One number from the selected records: mean / max / min of a window's loss, or ``peak``
    (the largest value of the loss-over-time series, averaged over the records)."""
    if how == "peak":
        values = [max(v for v in r["series"][mode] if v is not None)
                  for r in records if "series" in r]
        how = "mean"
    else:
        values = [r["losses_db"][mode].get(window) for r in records if mode in r["losses_db"]]
    values = [v for v in values if v is not None]
    if not values:
        return None
    return float({"mean": np.mean, "max": np.max, "min": np.min}[how](values))


def fmt(value):
    """A loss in dB for a table: 3 significant decimals, scientific when tiny."""
    if value is None:
        return "-"
    if value != 0 and abs(value) < 0.01:
        return f"{value:.2g}"
    return f"{value:.3f}" if abs(value) < 10 else f"{value:.2f}"


# --- the paper comparison ---------------------------------------------------------------------

def check_rows(study, records):
    """Evaluate the study's ``paper`` entries.

    Returns a list of dicts: ``label``, ``window``, ``columns`` (the profile values, or [""]),
    and ``rows``: [(mode, paper text, {column: our value})].
    """
    profiles = study.axes.get("profile") or [study.parameters.get("profile", "")]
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
        se = None
        per = r.get("per_realization", {})
        if candidate in per and best_mode in per and len(per[candidate][window]) > 1:
            d = np.array(per[candidate][window], float) - np.array(per[best_mode][window], float)
            se = float(np.std(d, ddof=1) / np.sqrt(len(d)))
        rows.append({"params": r["params"], "scenario": r["scenario"], "best_mode": best_mode,
                     "best": vals[best_mode], "candidate": cand,
                     "imm": L.get("imm", {}).get(window),
                     "margin": None if cand is None else cand - vals[best_mode], "se": se,
                     "realizations": r["realizations"],
                     "ok": cand is not None and cand <= vals[best_mode] + tolerance})
    return rows


def _md_table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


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
            rows.append([name, paper or "-"] + [fmt(ours[p]) for p in c["columns"]])
        lines += [_md_table(header, rows), ""]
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
                          r["realizations"], f"{r['best_mode']} {fmt(r['best'])}", fmt(r["imm"]),
                          fmt(r["candidate"]),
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
        lines += [_md_table(["scenario", "profile", "sigma_n (m)", "realisations",
                             "best of others (dB)", "imm", "adaptive", "margin", "se", "within"],
                            table), ""]
    if ue1_rows:
        lines += ["UE1 (`paper-fit`, whole window):", ""]
        lines += [_md_table(["sigma_n (m)", "realisations", "ops", "kf-cv", "kf-ca", "imm",
                             "adaptive", "target"],
                            [[r["params"]["sigma_n"], r["realizations"],
                              *[fmt(r["losses_db"][m]["whole"]) for m in
                                ("ops", "kf-cv", "kf-ca", "imm", "adaptive")],
                              "<= 1.0" if r["params"]["sigma_n"] <= 0.5 else "<= 3.0"]
                             for r in ue1_rows]), ""]
    return "\n".join(lines)


# --- the whole report -------------------------------------------------------------------------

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
    for name, study in loaded.items():
        t0 = time.perf_counter()
        res = run_sweep(study, out_dir / name, engine=engine, workers=workers,
                        scheduler=scheduler, progress=progress, force=force)
        timings[name] = (time.perf_counter() - t0, res.ran, res.skipped)
        results[name] = res
        sections.append(study_markdown(study, res.records, res.files["plot"], md_path.parent))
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
        "`<study>/results.json`. Profiles (docs/physics.md section 9): `paper-fit` = UE1 with x and y "
        "swapped, the paper's printed power model, ideal reflection, 1.5 s - the set-up that "
        "reproduces the published UE1 numbers; `as-printed` = the scenario as printed, coherent "
        "power, varactor reflection. Modes marked (reference) are not in the paper: "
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
