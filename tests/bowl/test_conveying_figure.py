"""The conveying figure marks where theory and MuJoCo disagree (``feedsim.bowl.plots.plot_conveying``)."""

from __future__ import annotations

import numpy as np

from feedsim.bowl import plots


def _row(a_g, f, slope, v_sim, v_th, m_sim="slide", m_th="slide"):
    return {
        "accel_g_measured": a_g,
        "freq_hz": f,
        "slope_rad": slope,
        "sim": {"motion": m_sim, "speed_m_s": v_sim, "jump_m": 0.0},
        "theory": {"motion": m_th, "speed_m_s": v_th},
        "speed_error_rel": (v_sim - v_th) / v_th,
    }


def test_disagreements_are_the_rows_beyond_the_goal_or_of_another_motion(tmp_path, monkeypatch):
    settings = [
        _row(2.0, 30.0, 0.0, 0.0312, 0.0296),  # +5 %: agrees
        _row(3.6, 30.0, 0.0, 0.0716, 0.0569),  # +26 %
        _row(2.0, 30.0, np.radians(3), 0.0136, 0.0107),  # +27 %, off the amplitude curve
        _row(3.5, 60.0, 0.0, 0.0417, 0.0275, "slide", "hop"),  # +52 % and another motion form
        _row(1.0, 30.0, np.radians(3), 0.00454, 0.00419),  # +8 %: agrees
    ]
    marked = [r["accel_g_measured"] for r in settings if plots._disagrees(r)]
    assert marked == [3.6, 2.0, 3.5]
    assert "sim slide / theory hop" in plots._err_label(settings[3])
    annotations: list[str] = []
    import matplotlib.axes

    orig = matplotlib.axes.Axes.annotate
    monkeypatch.setattr(
        matplotlib.axes.Axes,
        "annotate",
        lambda self, text, *a, **k: annotations.append(text) or orig(self, text, *a, **k),
    )
    a = np.linspace(0.1, 4.8, 20)
    curve = {"accel_g": a, "speed_coulomb": a * 0.015, "speed_smooth": a * 0.016, "jump_coulomb": a * 0.0}
    curve["thresholds"] = {"forward_slide": 0.37, "hop": 2.92}
    on = [{**r, "speed_m_s": r["sim"]["speed_m_s"], "jump_m": 0.0} for r in settings if r["slope_rad"] == 0.0]
    on = [r for r in on if r["freq_hz"] == 30.0]
    plots.plot_conveying(on, curve, tmp_path / "c.png", "t", settings=settings)
    assert (tmp_path / "c.png").stat().st_size > 10_000
    # the amplitude panel labels its one disagreement; the third panel labels all three off-curve settings
    assert sum("+26 %" in t for t in annotations) == 1
    assert any("+27 %" in t for t in annotations) and any("+52 %" in t for t in annotations)
    assert any("+8 %" in t for t in annotations)
