"""The plots as a newcomer reads them: nothing covered or clipped, every drawn kind of
thing in a legend, the paper's per-kind panels, the animation as GIF and MP4."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

pytest.importorskip("pybullet")
pytest.importorskip("matplotlib")

from hshc.sim.outputs.files import (  # noqa: E402
    plot_kind,
    plot_relative_distance,
    plot_trajectories,
)
from hshc.sim.runner import simulate  # noqa: E402
from hshc.sim.scenario import load_scenario  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def res():
    # 70 s of case 1: the UAV's whole survey (it overshoots the field's x bounds) and the
    # UGVs' first obstacle avoidance
    return simulate(load_scenario(ROOT / "scenarios" / "case1.yaml"), max_time=70.0)


def _boxes(fig, ax):
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    return ax.get_window_extent(r), ax.get_legend().get_window_extent(r)


def test_trajectories_legend_is_outside_and_nothing_is_clipped(res):
    import matplotlib.pyplot as plt

    fig = plot_trajectories(res)
    ax = fig.axes[0]
    axes_box, legend_box = _boxes(fig, ax)
    assert not axes_box.overlaps(legend_box)
    assert legend_box.x1 <= fig.bbox.x1 + 1  # and the legend is inside the figure
    xy = np.array([r[2:4] for r in res.telemetry], float)
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    assert x0 < xy[:, 0].min() and xy[:, 0].max() < x1
    assert y0 < xy[:, 1].min() and xy[:, 1].max() < y1
    b = res.bounds
    assert xy[:, 0].min() < b[0] or xy[:, 0].max() > b[2]  # the case that used to clip
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    for want in (
        "tree trunk",
        "tree canopy",
        "cube (obstacle)",
        "UAV survey (planned)",
        *res.robots,
    ):
        assert want in labels
    assert labels.count("tree trunk") == 1 and labels.count("cube (obstacle)") == 1
    plt.close(fig)


def test_relative_distance_explains_the_grey_segment(res):
    import matplotlib.pyplot as plt

    fig = plot_relative_distance(res)
    ax = fig.axes[0]
    axes_box, legend_box = _boxes(fig, ax)
    assert not axes_box.overlaps(legend_box)
    grey = [ln for ln in ax.get_lines() if ln.get_color() == "0.6"]
    assert grey
    assert "not held to the band" in grey[0].get_label()
    assert "not both run the formation term" in grey[0].get_label()
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert grey[0].get_label() in labels and any("permitted band" in x for x in labels)
    plt.close(fig)


@pytest.mark.parametrize("kind", ["uav", "ugv"])
def test_per_kind_panels_hold_states_and_events_of_that_kind_only(res, kind):
    import matplotlib.pyplot as plt

    fig = plot_kind(res, kind)
    top, bottom = fig.axes
    names = [n for n in res.robots if res.kinds[n] == kind]
    assert [t.get_text() for t in top.get_legend().get_texts()] == names
    assert [t.get_text() for t in top.get_yticklabels()] == res.mode_order[names[0]]
    rows = {f"{r}.{e}" for _t, r, _s, e in res.trace if r in names}
    assert {t.get_text() for t in bottom.get_yticklabels()} == rows
    marks = sum(len(ln.get_xdata()) for ln in bottom.get_lines())
    assert marks == sum(1 for _t, r, _s, _e in res.trace if r in names)
    plt.close(fig)


def test_cli_mp4_without_gif(tmp_path):
    pytest.importorskip("imageio_ffmpeg")
    import imageio.v3 as iio

    from hshc.cli import app

    out = tmp_path / "out"
    r = CliRunner().invoke(
        app,
        [
            "simulate",
            str(ROOT / "scenarios" / "case4.yaml"),
            "--out",
            str(out),
            "--mp4",
            "--max-time",
            "2",
            "--no-plots",
        ],
    )
    assert r.exit_code == 0, r.output
    assert not (out / "animation.gif").exists()
    frames = iio.imread(out / "animation.mp4", index=None, extension=".mp4")
    assert frames.shape == (10, 480, 640, 3)
    assert frames.std() > 5  # a picture, not a blank
    from hshc.sim.outputs.files import _mp4

    again = _mp4(list(iio.imread(out / "animation.mp4", index=None, extension=".mp4")))
    assert again == _mp4(list(iio.imread(out / "animation.mp4", index=None, extension=".mp4")))
