"""The δ plot's view of the feedback term at work: measured |δ| and the ideal envelope |δ0|·e^(−K(t−t0)) dashed."""

from __future__ import annotations

import math

from PySide6.QtCore import Qt
from PySide6.QtGui import QColor

import numpy as np
import pyqtgraph as pg

from core import RunResult
from core.envelope import envelope_curve, starts_off_path

# Where the two agree (RK4) they coincide: the envelope is a broad light dash and |δ| a thin line on it.
# Only the envelope is broad, at a few hundred points: a wide pen over every sample would cost
# several times more per frame (bench_envelope.py measures a frame with the envelope drawn).
NORM_COLOR = QColor(0, 110, 50)
ENVELOPE_COLOR = QColor(150, 150, 150)
NORM_NAME, ENVELOPE_NAME = "|δ|", "ideal"


class DeltaEnvelope:
    """Owns the |δ| curve and the dashed envelope of a δ plot: drawn for a run that starts off its path, else empty."""

    def __init__(self, plot: pg.PlotItem) -> None:
        self.plot = plot
        self.envelope_curve = pg.PlotDataItem(pen=pg.mkPen(ENVELOPE_COLOR, width=3, style=Qt.PenStyle.DashLine))
        self.norm_curve = pg.PlotDataItem(pen=pg.mkPen(NORM_COLOR, width=1))
        for z, curve in enumerate((self.envelope_curve, self.norm_curve), start=1):
            curve.setSkipFiniteCheck(True)
            curve.setZValue(z)  # above δx and δy, |δ| on top of its envelope
            plot.addItem(curve)
        self.gain = math.nan
        self._in_legend = False

    def begin(self, gain: float) -> None:
        """A run with gain K = ``gain`` begins: its first sample will say whether it starts off its path."""
        self.clear()
        self.gain = gain

    def follow(self, t: np.ndarray, dx: np.ndarray, dy: np.ndarray) -> float | None:
        """While a run goes: its samples so far (thinned, the first one kept); the top of |δ| drawn, or ``None``."""
        if not t.size or math.isnan(self.gain) or not starts_off_path(float(dx[0]), float(dy[0])):
            return None
        norm = np.hypot(dx, dy)
        self._set_downsampling(False)
        self.show(t, norm, envelope_curve(float(t[0]), float(t[-1]), float(norm[0]), self.gain))
        return float(norm.max())

    def show_run(self, run: RunResult | None) -> float | None:
        """A finished run (``None``: nothing); the top of its |δ| when drawn, else ``None``."""
        self.gain = math.nan
        if run is None or not len(run) or math.isnan(run.gain) or not starts_off_path(run.dx[0], run.dy[0]):
            self.clear()
            return None
        norm = run.error_norm
        self._set_downsampling(True)
        self.show(run.t, norm, envelope_curve(float(run.t[0]), float(run.t[-1]), float(norm[0]), run.gain))
        return float(np.max(norm[np.isfinite(norm)], initial=0.0))

    def show(self, t: np.ndarray, measured_norm: np.ndarray, envelope: tuple[np.ndarray, np.ndarray]) -> None:
        """Draw measured |δ| against ``t`` and the envelope, given as its own ``(times, values)``."""
        self.norm_curve.setData(t, measured_norm)
        self.envelope_curve.setData(*envelope)
        if not self._in_legend and self.plot.legend is not None:
            self.plot.legend.addItem(self.norm_curve, NORM_NAME)
            self.plot.legend.addItem(self.envelope_curve, ENVELOPE_NAME)
            self._in_legend = True

    def clear(self) -> None:
        """Nothing drawn (a run on its path, or none)."""
        self.norm_curve.setData([], [])
        self.envelope_curve.setData([], [])
        if self._in_legend and self.plot.legend is not None:
            self.plot.legend.removeItem(self.norm_curve)
            self.plot.legend.removeItem(self.envelope_curve)
            self._in_legend = False

    def legend_cleared(self) -> None:
        """The plot's legend was emptied (the plots restyle it for each run shown): add the entries again when drawn."""
        self._in_legend = False

    def curve_data(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """What each curve holds now (for tests)."""
        return {"norm": self.norm_curve.getData(), "envelope": self.envelope_curve.getData()}

    def _set_downsampling(self, enabled: bool) -> None:
        # Only |δ| has a point per sample; the envelope's few hundred never need thinning.
        self.norm_curve.setDownsampling(auto=enabled, method="peak")
        self.norm_curve.setClipToView(enabled)
