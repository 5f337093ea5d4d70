"""What the figures show (read back from the matplotlib figures before they are saved): the
run's loss panel and realisation, z where it varies, split panels for many modes, error bands,
the paper's values, and no exact zero on a log axis."""

import numpy as np
import pytest

from ris_predictive_control.cosim import plots
from ris_predictive_control.cosim.run import simulate
from ris_predictive_control.cosim.scenarios import load_scenario
from ris_predictive_control.cosim.sweep.study import study_from_data


@pytest.fixture
def figures(monkeypatch):
    """The figures the plot functions would save, in order."""
    saved = []
    monkeypatch.setattr(plots, "save_figure", lambda fig, path, dpi=None: saved.append(fig))
    return saved


def visible_axes(fig):
    return [ax for ax in fig.axes if ax.get_visible()]


def small_run(name, **options):
    sc = load_scenario(name, M=4, N=4, duration=0.3, realizations=2, **options)
    return simulate(sc, ["ideal", "naive", "ops"])


def test_power_figure_has_a_loss_panel_and_names_the_realisation(figures, tmp_path):
    plots.plot_power(small_run("ue1"), tmp_path)
    (fig,) = figures
    top, bottom = visible_axes(fig)
    assert "realisation 1 of 2" in top.get_title()
    assert bottom.get_ylabel() == "loss vs ideal (dB)"
    assert {line.get_label() for line in bottom.get_lines()} == {"naive", "ops"}


@pytest.mark.parametrize("name, rows", [("ue1", 2), ("ue3", 3)])
def test_trajectory_figure_shows_z_only_where_it_varies(name, rows, figures, tmp_path):
    plots.plot_trajectory(small_run(name), tmp_path)
    assert [ax.get_ylabel() for ax in visible_axes(figures[0])] == ["x (m)", "y (m)", "z (m)"][:rows]


def study(**changes):
    data = {"name": "s", "scenario": "ue1", "modes": ["naive", "ops", "opa", "kf-cv", "kf-ca"],
            "axes": {"sigma_n": [0.1, 1.0]}, "plot": {"kind": "lines", "x": "sigma_n",
                                                      "yscale": "log"},
            "paper": [{"label": "at 1 m", "where": {"sigma_n": 1.0},
                       "paper": {"naive": "slightly > 4.3", "ops": "< naive"}}]}
    data.update(changes)
    return study_from_data(data)


def record(sigma_n, losses):
    return {"params": {"sigma_n": sigma_n}, "seed": int(sigma_n * 10),
            "losses_db": {m: {"whole": float(np.mean(v))} for m, v in losses.items()},
            "per_realization": {m: {"whole": v} for m, v in losses.items()}, "realizations": 2}


def test_many_modes_split_into_two_rows_with_bands_and_the_paper_values(figures, tmp_path):
    recs = [record(s, {"naive": [4.0, 4.4], "ops": [0.0, 0.0], "opa": [1.0, 1.2],
                       "kf-cv": [0.5, 0.7], "kf-ca": [0.6, 0.8]}) for s in (0.1, 1.0)]
    plots.plot_study(study(), recs, tmp_path / "s.png")
    paper_modes, reference = visible_axes(figures[0])
    labels = [line.get_label() for line in paper_modes.get_lines()]
    assert labels[:3] == ["naive", "ops", "opa"] and "paper" in labels
    assert [line.get_label() for line in reference.get_lines()][:3] == ["ops", "kf-cv", "kf-ca"]
    star = next(line for line in paper_modes.get_lines() if line.get_label() == "paper")
    assert list(star.get_xdata()) == [1.0] and list(star.get_ydata()) == [4.3]
    ops = next(line for line in paper_modes.get_lines() if line.get_label() == "ops")
    assert np.isnan(ops.get_ydata()).all()              # exact zeros are left off the log axis
    assert len(paper_modes.collections) >= 2            # the error bands of naive and opa


def test_paper_values_are_read_from_the_paper_text():
    assert plots.paper_value("slightly > 4.3") == 4.3
    assert plots.paper_value("5.6e-4") == 5.6e-4
    assert plots.paper_value("~10 (flat)") == 10.0
    assert plots.paper_value("> OPS") is None and plots.paper_value(None) is None
