"""The panel's values kept between launches in QSettings, under ``parameters/`` (a file or the platform's store)."""

from __future__ import annotations

import math
from typing import Any

from PySide6.QtCore import QSettings

from app.model.law_choice import LawChoice
from app.model.parameters import CUSTOM_PRESET, FILE_PRESET, SPEEDS, Parameters
from app.model.start_choice import StartChoice
from core import EdgePolicy, Elbow, Mode, PlotMode, Solver

SETTINGS_GROUP = "parameters"
NUMBERS = ("l1", "l2", "vmax", "h", "gain", "tmin", "tmax")
TEXTS = ("x_expr", "y_expr")
# The panel's fixed choices; a settings file may hold any text where they are.
CHOICES: dict[str, type[Mode] | type[PlotMode] | type[Solver] | type[Elbow] | type[EdgePolicy]] = {
    "mode": Mode,
    "plot_mode": PlotMode,
    "solver": Solver,
    "elbow": Elbow,
    "edge": EdgePolicy,
}
REAL_TIME_INDEX = 1


def save_parameters(settings: QSettings, parameters: Parameters, preset: str) -> None:
    """Store ``parameters`` and the chosen preset (a loaded file is not kept: it may be gone next time)."""
    settings.beginGroup(SETTINGS_GROUP)
    for name in NUMBERS + TEXTS:
        settings.setValue(name, getattr(parameters, name))
    for name in CHOICES:
        # Enum members as their plain text, which any settings format reads back.
        settings.setValue(name, str(getattr(parameters, name)))
    # As text: INI files read booleans back as the strings "true"/"false".
    settings.setValue("retime", "true" if parameters.retime else "false")
    for key, text in {**parameters.start.settings(), **parameters.law.settings()}.items():
        settings.setValue(key, text)
    speeds = [speed for speed, _ in SPEEDS]
    settings.setValue("speed_index", speeds.index(parameters.speed) if parameters.speed in speeds else REAL_TIME_INDEX)
    settings.setValue("preset", CUSTOM_PRESET if preset == FILE_PRESET else preset)
    settings.endGroup()


def stored_parameters(settings: QSettings) -> tuple[Parameters, str] | None:
    """What :func:`save_parameters` stored, and the preset; ``None`` when nothing was. Unreadable values keep
    their defaults."""
    defaults = Parameters()
    settings.beginGroup(SETTINGS_GROUP)
    try:
        if not settings.contains("mode"):
            return None
        values: dict[str, Any] = {}
        for name in NUMBERS:
            try:
                value = float(str(settings.value(name, getattr(defaults, name))))
            except (TypeError, ValueError):
                value = getattr(defaults, name)
            values[name] = value if math.isfinite(value) else getattr(defaults, name)
        for name in TEXTS:
            values[name] = str(settings.value(name, getattr(defaults, name)))
        for name, kind in CHOICES.items():
            text = str(settings.value(name, getattr(defaults, name)))
            values[name] = kind(text) if text in set(kind) else getattr(defaults, name)
        values["retime"] = str(settings.value("retime", "false")).lower() == "true"
        values["start"] = StartChoice.from_settings(settings.value)
        values["law"] = LawChoice.from_settings(settings.value)
        try:
            speed_index = int(str(settings.value("speed_index", REAL_TIME_INDEX)))
        except (TypeError, ValueError):
            speed_index = REAL_TIME_INDEX
        values["speed"] = SPEEDS[speed_index][0] if 0 <= speed_index < len(SPEEDS) else 1.0
        preset = str(settings.value("preset", CUSTOM_PRESET))
    finally:
        settings.endGroup()
    return Parameters(**values), preset
