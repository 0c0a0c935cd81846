"""The static PNG figures: their fixed margins (in place of tight_layout) keep every text inside
the image and the panels apart, judged on the drawn figure's own text extents; the process pool,
after the warm-up that runs beside the C++ pipeline, draws pixel for pixel what one process
draws; the PNGs are opaque RGB."""
import numpy as np
import pytest

from freeswing.report import static


def _jobs(data, *names):
    return [j for j in static.static_jobs(data) if j.func.split(":")[1] in names]


@pytest.fixture
def kept_figures(monkeypatch):
    """The figures the plot functions draw (plots.mpl.figure makes matplotlib Figures, no pyplot)."""
    import matplotlib.figure

    made = []

    class Kept(matplotlib.figure.Figure):
        def __init__(self, *a, **k):
            super().__init__(*a, **k)
            made.append(self)

    monkeypatch.setattr(matplotlib.figure, "Figure", Kept)
    return made


@pytest.mark.slow
def test_margins_keep_texts_inside_and_panels_apart(tiny_data, tmp_path, kept_figures):
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    for job in _jobs(tiny_data, "lock_angle_png", "adjustment_png", "planning_png", "trajectory_png"):
        static.run_job(str(tmp_path), job)
    figs = list(kept_figures)
    assert len(figs) >= 6  # lock angle, adjustment, a task's three planning figures, a trajectory
    for fig in figs:
        canvas = FigureCanvasAgg(fig)
        canvas.draw()
        r = canvas.get_renderer()
        W, H = fig.bbox.width, fig.bbox.height
        # every axes with what it drew around it (tick labels, axis labels, title, legend)
        for a in fig.axes:
            b = a.get_tightbbox(r)
            assert b.x0 >= -1 and b.y0 >= -1 and b.x1 <= W + 1 and b.y1 <= H + 1, (a.get_title(), b, W, H)
        flat = [a for a in fig.axes if not hasattr(a, "zaxis") and a.get_label() != "<colorbar>"]
        for i, a in enumerate(flat):  # 2-D panels: labelled boxes never overlap another panel
            for b in flat[i + 1:]:
                assert not a.get_tightbbox(r).overlaps(b.get_window_extent(r)), (a.get_title(), b.get_title())
                assert not b.get_tightbbox(r).overlaps(a.get_window_extent(r)), (a.get_title(), b.get_title())


def test_pool_after_background_warm_up_draws_what_one_process_draws(tiny_data, tmp_path, monkeypatch):
    from PIL import Image

    jobs = _jobs(tiny_data, "lock_angle_png", "trajectory_png")[:2]
    assert len(jobs) == 2
    monkeypatch.setattr(static, "_warming", {"thread": None, "done": False})
    static.warm_up_in_background()
    assert static._warming["thread"] is not None
    pooled = static.StaticRender(tmp_path / "pool", jobs, workers=2).wait()
    assert static._warming == {"thread": None, "done": True}  # joined before the fork
    static.warm_up_in_background()  # done: not started again
    assert static._warming["thread"] is None
    serial = static.StaticRender(tmp_path / "one", jobs, workers=1).wait()
    assert pooled == serial
    for _, name in (f for files in serial.values() for f in files):
        with Image.open(tmp_path / "pool" / name) as a, Image.open(tmp_path / "one" / name) as b:
            assert a.mode == b.mode == "RGB" and a.size == b.size and a.size[0] > 500
            assert np.array_equal(np.asarray(a), np.asarray(b)), name
