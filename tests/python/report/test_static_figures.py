"""The static PNG figures: their fixed margins (in place of tight_layout) keep every text inside
the image and the panels apart, judged on the drawn figure's own text extents; the process pool,
after the warm-up that runs beside the C++ pipeline, draws pixel for pixel what one process
draws; the PNGs are opaque RGB."""
import numpy as np
import pytest

from freeswing.report import static


def _jobs(data, *names):
    return [j for j in static.static_jobs(data) if j.func.__name__ in names]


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


def assert_titles_fit(fig, r):
    """Every axes title of the drawn figure stays 0.1 inch inside the image, and the titles of
    side-by-side panels stay within their own column: no further than halfway into the gap
    (between the panels' labelled boxes) to the next panel, so no two titles touch."""
    W, H = fig.bbox.width, fig.bbox.height
    pad = 0.1 * fig.dpi
    flat = sorted((a for a in fig.axes if not hasattr(a, "zaxis") and a.get_label() != "<colorbar>"),
                  key=lambda a: a.get_window_extent(r).x0)
    for a in fig.axes:
        if not a.get_title():
            continue
        t = a.title.get_window_extent(r)
        assert pad <= t.x0 and t.x1 <= W - pad and pad <= t.y0 and t.y1 <= H - pad, (a.get_title(), t, W, H)
    for a, b in zip(flat[:-1], flat[1:]):
        ea, eb = a.get_window_extent(r), b.get_window_extent(r)
        if ea.y1 < eb.y0 or eb.y1 < ea.y0:  # not side by side
            continue
        mid = 0.5 * (ea.x1 + b.get_tightbbox(r).x0)
        if a.get_title():
            assert a.title.get_window_extent(r).x1 <= mid, (a.get_title(), mid)
        if b.get_title():
            assert b.title.get_window_extent(r).x0 >= mid, (b.get_title(), mid)


def test_adjustment_titles_stay_inside_the_image_and_their_panel(tiny_data, tmp_path, kept_figures):
    """Figs. 4-5: the long one-line title of Fig. 4 ran to the image's left edge and into Fig. 5's."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    static.run_job(str(tmp_path), _jobs(tiny_data, "adjustment_png")[0])
    (fig,) = kept_figures
    assert [a.get_title()[:6] for a in fig.axes[:2]] == ["Fig. 4", "Fig. 5"]
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    assert_titles_fit(fig, canvas.get_renderer())


@pytest.mark.slow
def test_margins_keep_texts_inside_and_panels_apart(tiny_data, tmp_path, kept_figures):
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    for job in _jobs(tiny_data, "lock_angle_png", "adjustment_png", "planning_png", "trajectory_png"):
        static.run_job(str(tmp_path), job)
    figs = list(kept_figures)
    assert len(figs) >= 4  # lock angle, adjustment, a task's planning figure (Figs. 8-10 from one), a trajectory
    for fig in figs:
        canvas = FigureCanvasAgg(fig)
        canvas.draw()
        r = canvas.get_renderer()
        assert_titles_fit(fig, r)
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
    monkeypatch.setattr(static, "_warming", {"thread": None, "done": False, "cpu_s": 0.0})
    static.warm_up_in_background()
    assert static._warming["thread"] is not None
    pooled = static.StaticRender(tmp_path / "pool", jobs, workers=2).wait()
    assert static._warming["thread"] is None and static._warming["done"]  # joined before the fork
    assert static._warming["cpu_s"] > 0
    static.warm_up_in_background()  # done: not started again
    assert static._warming["thread"] is None
    serial = static.StaticRender(tmp_path / "one", jobs, workers=1).wait()
    assert pooled == serial
    for _, name in (f for files in serial.values() for f in files):
        with Image.open(tmp_path / "pool" / name) as a, Image.open(tmp_path / "one" / name) as b:
            assert a.mode == b.mode == "RGB" and a.size == b.size and a.size[0] > 500
            assert np.array_equal(np.asarray(a), np.asarray(b)), name


def test_obstacles_are_drawn_in_the_workspace_and_path_figures(tiny_data, tmp_path, kept_figures, monkeypatch):
    """The summary's obstacles in fig6 (workspace) and in fig8/fig9 (straight line, paths): a box
    drawn as its six faces through the corners computed here, a sphere as a surface at its radius,
    each named; and outlined in the fig7 section the plane cuts."""
    import copy
    from itertools import product

    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    c = np.asarray(tiny_data.result.pose_at_failure)[:3, 3]
    d = copy.copy(tiny_data)
    d.obstacles = [
        {"name": "truss", "kind": "box", "center": (c + [1, 0, 0]).tolist(), "rotation": np.eye(3).tolist(),
         "size": [0.4, 0.6, 2.0], "bounds": np.r_[c + [0.8, -0.3, -1], c + [1.2, 0.3, 1]].tolist()},
        {"name": "tank", "kind": "sphere", "center": (c - [0, 2, 0]).tolist(), "rotation": np.eye(3).tolist(),
         "radius": 0.5, "bounds": np.r_[c - [0.5, 2.5, 0.5], c - [-0.5, 1.5, -0.5]].tolist()}]
    from freeswing.plots import dwwikp, planning

    # What is drawn is judged on the figures themselves: rendering them to PNG adds nothing here.
    for mod in (dwwikp, planning):
        monkeypatch.setattr(mod, "save", lambda fig, path, dpi=100: None)
    for job in _jobs(d, "workspace_png", "sections_png", "planning_png")[:3]:  # fig6, fig7, one task's
        static.run_job(str(tmp_path), job)
    corners = {tuple(np.round(c + [1, 0, 0] + np.array(s) * [0.2, 0.3, 1.0], 9)) for s in product((-1, 1), repeat=3)}
    drawn = {}
    for fig in kept_figures:
        for ax in fig.axes:
            if hasattr(ax, "zaxis"):
                names = {t.get_text() for t in ax.texts}
                polys = [np.asarray(p._faces) for p in ax.collections if isinstance(p, Poly3DCollection)]
                box_pts = {tuple(np.round(v, 9)) for f in polys if f.shape == (6, 4, 3) for v in f.reshape(-1, 3)}
                on_sphere = [np.abs(np.linalg.norm(f.reshape(-1, 3) - (c - [0, 2, 0]), axis=1) - 0.5).max()
                             for f in polys if len(f) > 6]
                drawn[ax.get_title()] = ({"truss", "tank"} <= names, box_pts == corners,
                                         bool(on_sphere) and min(on_sphere) < 1e-9)
            else:
                hatched = [p for p in ax.patches if p.get_hatch() == "//"]
                drawn.setdefault("sections", []).append(len(hatched))
    titles = [t for t in drawn if t != "sections"]
    # fig6's two panels (samples, envelope), and the 3-D axes fig8 and fig9 share (drawn once:
    # its title is the last one drawn over it, fig9's)
    assert any(t.startswith("degraded workspace") for t in titles) and any(t.startswith("envelope") for t in titles)
    assert any(t.startswith("Fig. 9") for t in titles)
    for t in titles:
        assert tuple(map(bool, drawn[t])) == (True, True, True), (t, drawn[t])
    assert max(drawn["sections"]) >= 1  # the section through the pose at failure cuts the truss


def test_png_writer_round_trips_through_an_independent_reader(tmp_path):
    """plots.mpl.write_png's files decode with PIL (a separate PNG implementation) to the exact
    pixels given, odd sizes and every byte value included; anything but RGB uint8 is refused."""
    from PIL import Image

    from freeswing.plots.mpl import png_bytes, write_png

    rng = np.random.default_rng(3)
    for h, w in ((1, 1), (7, 13), (120, 333)):
        rgb = rng.integers(0, 256, (h, w, 3), dtype=np.uint8)
        rgb[0, 0] = (0, 128, 255)
        p = write_png(tmp_path / f"p{h}x{w}.png", rgb)
        with Image.open(p) as im:
            assert im.format == "PNG" and im.mode == "RGB" and im.size == (w, h)
            assert np.array_equal(np.asarray(im), rgb)
    flat = np.full((200, 300, 3), 255, np.uint8)  # a figure's background: compressed
    assert len(png_bytes(flat)) < flat.nbytes / 50
    for bad in (np.zeros((4, 4, 4), np.uint8), np.zeros((4, 4, 3), np.float32), np.zeros((4, 4), np.uint8)):
        with pytest.raises(ValueError, match="png_bytes"):
            png_bytes(bad)


def _record_job(folder, index: int, wait_for_other: bool = False) -> None:
    """A job that notes which process ran it; with ``wait_for_other`` it first waits (up to a
    minute) until a job has started in another process (so that the test does not depend on
    how fast a worker starts)."""
    import os
    import time
    from pathlib import Path

    Path(folder, f"job{index}.pid").write_text(str(os.getpid()))
    t0 = time.monotonic()
    while wait_for_other and time.monotonic() - t0 < 60:
        pids = {p.read_text() for p in Path(folder).glob("*.pid")}
        if pids - {str(os.getpid())}:
            break
        time.sleep(0.01)
    time.sleep(0.05)


def test_the_calling_process_draws_its_share_of_the_jobs(tmp_path):
    """With workers=2 the pool is one forked process and the caller: the worker takes the jobs
    from the dearest down, the caller from the cheapest up, each job runs exactly once, and
    the files come back in the given order."""
    import os

    n = 6
    jobs = [static.Job("s", [(f"j{i}", f"job{i}.pid")], _record_job,
                       {"index": i, "wait_for_other": i == n - 1}, cost=float(n - i)) for i in range(n)]
    out = static.StaticRender(tmp_path, jobs[::-1], workers=2).wait()
    assert out == {"s": [(f"j{i}", f"job{i}.pid") for i in range(n)][::-1]}
    pids = [int((tmp_path / f"job{i}.pid").read_text()) for i in range(n)]
    mine = [i for i, p in enumerate(pids) if p == os.getpid()]
    theirs = [i for i, p in enumerate(pids) if p != os.getpid()]
    assert mine and theirs and len(set(pids)) == 2, pids
    assert max(theirs) < min(mine), pids  # they met in the middle of the cost order


def _die_in_a_worker(folder, parent: int) -> None:
    import os
    from pathlib import Path

    if os.getpid() != parent:
        Path(folder, "killed.pid").write_text(str(os.getpid()))
        os._exit(3)  # a worker killed mid-job
    Path(folder, "dear.txt").write_text("drawn here")


def test_a_killed_worker_leaves_its_jobs_to_the_caller(tmp_path, capfd):
    import os

    jobs = [static.Job("s", [("dear", "dear.txt")], _die_in_a_worker, {"parent": os.getpid()}, cost=9)]
    jobs += [static.Job("s", [(f"j{i}", f"job{i}.pid")], _record_job,
                        {"index": i, "wait_for_other": i == 2}) for i in range(3)]
    out = static.StaticRender(tmp_path, jobs, workers=2).wait()
    assert [f for _, f in out["s"]] == ["dear.txt", "job0.pid", "job1.pid", "job2.pid"]
    assert (tmp_path / "dear.txt").read_text() == "drawn here"
    assert all((tmp_path / f"job{i}.pid").is_file() for i in range(3))
    assert "the figure processes stopped" in capfd.readouterr().err


def test_fig10_is_cut_out_of_fig9_and_fig8_is_the_workspace(tiny_data, tmp_path):
    """One planning figure makes Figs. 8-10: Fig. 10's pixels are found, exactly, inside Fig. 9
    (its profile panel, on the right half); Fig. 8 is the workspace part only (as tall as Fig. 9,
    at most its left 60 %)."""
    from PIL import Image

    job = _jobs(tiny_data, "planning_png")[0]
    static.run_job(str(tmp_path), job)
    names = [f for _, f in job.files]
    f8, f9, f10 = (np.asarray(Image.open(tmp_path / n)) for n in names)
    assert f8.shape[0] == f9.shape[0] and f8.shape[1] <= 0.6 * f9.shape[1]
    h, w = f10.shape[:2]
    H, W = f9.shape[0] - h + 1, f9.shape[1] - w + 1
    # offsets whose four corners match, then the whole block
    corner = np.ones((H, W), bool)
    for dy, dx in ((0, 0), (0, w - 1), (h - 1, 0), (h - 1, w - 1), (h // 2, w // 2)):
        corner &= (f9[dy:dy + H, dx:dx + W] == f10[dy, dx]).all(axis=2)
    found = [(y, x) for y, x in zip(*np.nonzero(corner))
             if x >= f9.shape[1] // 2 and np.array_equal(f9[y:y + h, x:x + w], f10)]
    assert found, "Fig. 10 is not a cut-out of Fig. 9"
    assert not np.array_equal(f8, f9[:, :f8.shape[1]])  # its own line, legend and title over the workspace
