"""Which time plots are shown and in which angle unit: checkable actions in View → Time plots and the plots' own
right-click menu, kept across launches."""

from __future__ import annotations

from PySide6.QtCore import QObject, QPoint, QSettings, Qt
from PySide6.QtGui import QAction
from PySide6.QtWidgets import QMenu

from app.model.texts import wrap_tip
from app.plots.plot_panels import DEFAULT_PANELS, SPECS, Panel
from app.plots.plots import TimePlots
from app.plots.readouts import ReadoutPanel

PANELS_KEY = "plots/panels"
DEGREES_KEY = "plots/degrees"


class PlotChoice(QObject):
    """The checkable actions that choose the time plots (at least one stays) and radians or degrees."""

    def __init__(self, plots: TimePlots, readouts: ReadoutPanel, parent: QObject | None = None) -> None:
        super().__init__(parent)
        self._plots = plots
        self._readouts = readouts
        self.panel_actions: dict[Panel, QAction] = {}
        for panel, spec in SPECS.items():
            action = QAction(spec.title, self)
            action.setObjectName(f"plot_{panel.value}_action")
            action.setCheckable(True)
            action.setChecked(panel in DEFAULT_PANELS)
            action.setToolTip(wrap_tip(spec.tip))
            action.setStatusTip(spec.tip)
            action.toggled.connect(self._apply)
            self.panel_actions[panel] = action
        self.degrees_action = QAction("Angles in degrees", self)
        self.degrees_action.setObjectName("degreesAction")
        self.degrees_action.setCheckable(True)
        self.degrees_action.setStatusTip("Show joint angles and rates in degrees instead of radians")
        self.degrees_action.toggled.connect(self._apply)
        self._restoring = False
        plots.setContextMenuPolicy(Qt.ContextMenuPolicy.CustomContextMenu)
        plots.customContextMenuRequested.connect(self._context_menu)
        self._apply()

    def populate(self, menu: QMenu) -> None:
        """Add the plot choices and the angle unit to ``menu``."""
        for action in self.panel_actions.values():
            menu.addAction(action)
        menu.addSeparator()
        menu.addAction(self.degrees_action)

    def _context_menu(self, position: QPoint) -> None:
        menu = QMenu(self._plots)
        self.populate(menu)
        menu.exec(self._plots.mapToGlobal(position))

    @property
    def panels(self) -> list[Panel]:
        """The plots ticked, top to bottom."""
        return [panel for panel, action in self.panel_actions.items() if action.isChecked()]

    def show_panel(self, panel: Panel) -> None:
        """Tick ``panel``'s plot (the others stay as they are)."""
        self.panel_actions[panel].setChecked(True)

    def _apply(self) -> None:
        if self._restoring:
            return
        chosen = self.panels
        if not chosen:
            # The last plot cannot go: the plots area would be empty. Tick it back.
            sender = self.sender()
            if isinstance(sender, QAction):
                sender.setChecked(True)
            return
        degrees = self.degrees_action.isChecked()
        self._plots.set_panels(chosen)
        self._plots.set_degrees(degrees)
        self._readouts.set_degrees(degrees)

    def restore(self, settings: QSettings) -> None:
        """The choice saved at the last launch (unknown names are ignored)."""
        saved = settings.value(PANELS_KEY)
        if isinstance(saved, str):
            saved = [saved]
        self._restoring = True
        try:
            if isinstance(saved, list):
                wanted = {str(name) for name in saved}
                if any(panel.value in wanted for panel in SPECS):
                    for panel, action in self.panel_actions.items():
                        action.setChecked(panel.value in wanted)
            self.degrees_action.setChecked(str(settings.value(DEGREES_KEY, "false")).lower() == "true")
        finally:
            self._restoring = False
        self._apply()

    def save(self, settings: QSettings) -> None:
        """Keep the choice for the next launch."""
        settings.setValue(PANELS_KEY, [panel.value for panel in self.panels])
        settings.setValue(DEGREES_KEY, self.degrees_action.isChecked())
