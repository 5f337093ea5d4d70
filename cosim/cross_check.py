"""The same point computed by two studies must agree within its errors: the report's check.

Two records are the same point when they resolve to the same scenario, trajectory, run
parameters and Kalman options, apart from the seed and the number of realisations. Their
losses then estimate the same number from independent realisations (different seeds): the
difference over its standard error, z, should rarely exceed 3. Noise-free deterministic points
(one realisation, no standard error) must agree exactly.
"""

import json

from ..controller.kalman import KalmanOptions
from .estimates import difference, format_estimate, markdown_table, point_estimate
from .scenarios import load_scenario
from .sweep.study import resolve_point

Z_LIMIT = 3.0
EXACT = 1e-9      # dB, for points without a standard error


def point_identity(study, params):
    """A string that two records of the same point share (seed and realisations left out)."""
    name, kwargs, kalman = resolve_point(study, params)
    sc = load_scenario(name, **kwargs)
    config = {k: v for k, v in sc.config.as_dict().items() if k not in ("seed", "realizations")}
    return json.dumps([sc.name, sc.profile, sc.trajectory, config, repr(KalmanOptions(**kalman))],
                      sort_keys=True, default=str)


def shared_points(results):
    """[(identity, [(study name, record)])] of the points that two or more studies computed
    (``results``: study name -> sweep result)."""
    groups = {}
    for name, res in results.items():
        for rec in res.records:
            groups.setdefault(point_identity(res.study, rec["params"]), []).append((name, rec))
    return [(key, members) for key, members in groups.items()
            if len({n for n, _ in members}) > 1]


def comparisons(results, window="whole"):
    """Rows (label, study a, study b, mode, Estimate a, Estimate b, z or None, agrees) for every
    pair of studies that computed the same point, every mode both ran."""
    rows = []
    for key, members in shared_points(results):
        scenario, profile, _, config, _ = json.loads(key)
        label = (f"{scenario} ({profile}), sigma_n = {config['sigma_n']:g} m, "
                 f"t_d = {config['t_d'] * 1e3:g} ms, {config['duration']:g} s, "
                 f"{config['M']} x {config['N']}")
        (name_a, a), rest = members[0], members[1:]
        for name_b, b in rest:
            if name_b == name_a:
                continue
            for mode in sorted(set(a["losses_db"]) & set(b["losses_db"])):
                ea, eb = point_estimate(a, mode, window), point_estimate(b, mode, window)
                if ea is None or eb is None:
                    continue
                d, _, z = difference(ea, eb)
                if ea.se is None or eb.se is None:
                    agrees = abs(d) <= EXACT
                else:
                    agrees = z is None or abs(z) <= Z_LIMIT
                rows.append((label, name_a, name_b, mode, ea, eb, z, agrees))
    return rows


def cross_check_markdown(results, window="whole"):
    """The report's section: one row per shared point, study pair and mode."""
    rows = comparisons(results, window)
    if not rows:
        return ""
    fmt = lambda v: f"{v:.3g}"                                           # noqa: E731
    table = [[label, a, b, mode, format_estimate(ea, fmt), format_estimate(eb, fmt),
              "-" if z is None else f"{z:+.2f}", "yes" if ok else "**no**"]
             for label, a, b, mode, ea, eb, z, ok in rows]
    bad = sum(not r[-1] for r in rows)
    return "\n".join([
        "## The same point in two studies", "",
        f"Points that two studies computed with independent realisations (different seeds), "
        f"`{window}` window: z = difference / its standard error; they agree when |z| <= "
        f"{Z_LIMIT:g} (noise-free one-realisation points: exactly, to {EXACT:g} dB). "
        f"{len(rows) - bad} of {len(rows)} comparisons agree"
        + (f"; {bad} do not (marked)." if bad else "."), "",
        markdown_table(["point", "study", "other study", "mode", "ours there",
                        "ours in the other", "z", "agree"], table), ""])
