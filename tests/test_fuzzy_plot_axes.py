"""The control-surface figure's heatmap (smfc_fmi/sim/fuzzy_plots.surface_figure): its axes
are labelled with the inputs in order (x the first, y the second), its colour bar with the
output, and the contour lines are drawn over the same grid."""

from __future__ import annotations

import numpy as np
import pytest
from test_fis import TIPPER

from smfc_fmi.describe.fis import parse_fis
from smfc_fmi.sim import fuzzy_plots as fp

pytestmark = pytest.mark.unit


def test_heatmap_axes_follow_the_inputs() -> None:
    spec = parse_fis(TIPPER).system.lower()
    fig = fp.surface_figure(spec, n=7)
    ax3, ax, bar = fig.axes[:3]
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("service", "food")
    assert bar.get_ylabel() == "tip"
    s = fp.surface(spec, n=7)
    # cells centred on the grid points (shading "auto"): half a cell beyond each end
    half = (s.x[1] - s.x[0]) / 2
    assert ax.get_xlim() == pytest.approx((s.x[0] - half, s.x[-1] + half))
    assert ax.get_ylim() == pytest.approx((s.y[0] - half, s.y[-1] + half))
    assert np.asarray(ax.collections[0].get_array()).reshape(7, 7) == pytest.approx(s.z)
    assert len(ax.collections) > 1  # the contour lines
    assert ax3.get_title() == "tipper: control surface"
