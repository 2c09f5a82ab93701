"""File → Export animation…: the dialog, the file name, and the export with progress and Cancel through the window's long work."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from PySide6.QtCore import QSettings
from PySide6.QtWidgets import QFileDialog, QWidget

from app.files.animation.dialog import AnimationDialog
from app.files.animation.export import AnimationExport
from app.files.animation.settings import FORMATS, AnimationFormat, AnimationSettings, missing_by_format, missing_note
from app.files.export_dialog import show_export_dialog
from app.files.folders import FileKind, FolderMemory
from app.files.frame_view import FrameExtras
from app.model import Run, WindowModel
from app.model.jobs import Clock
from app.services.messages import MessageCenter
from app.services.progress import LongWork
from core import SimulationError

_SETTINGS_KEY = "animation/"


def target_path(path: str, chosen: AnimationFormat) -> tuple[Path, AnimationFormat]:
    """The file to write and its format: a typed ``.gif`` or ``.mp4`` wins over the dialog's choice; no suffix gets it.

    >>> target, chosen = target_path("/tmp/arm", AnimationFormat.GIF)
    >>> target.name, chosen
    ('arm.gif', <AnimationFormat.GIF: 'gif'>)
    >>> target_path("/tmp/arm.MP4", AnimationFormat.GIF)[1]
    <AnimationFormat.MP4: 'mp4'>
    """
    target = Path(path)
    suffix = target.suffix.lower().lstrip(".")
    if suffix in {animation_format.value for animation_format in AnimationFormat}:
        return target, AnimationFormat(suffix)
    return target.with_name(target.name + FORMATS[chosen].suffix), chosen


class AnimationCommand:
    """What File → Export animation… does, from the dialog to the written file; everything said goes through ``messages``."""

    def __init__(
        self,
        parent: QWidget,
        model: WindowModel,
        settings: QSettings,
        folders: FolderMemory,
        long_work: LongWork,
        messages: MessageCenter,
        clock: Clock,
    ) -> None:
        self.parent = parent
        self.model = model
        self.settings = settings
        self.folders = folders
        self.long_work = long_work
        self.messages = messages
        self.clock = clock
        #: The dialog while it is open (tests fill it in as a user would).
        self.dialog: AnimationDialog | None = None
        #: The latest export started, until it ends.
        self.export: AnimationExport | None = None

    def last_choices(self) -> AnimationSettings:
        """What the dialog offers first: the choices of the last export, if they are still valid, else GIF's defaults."""
        value = self.settings.value(_SETTINGS_KEY + "format", AnimationFormat.GIF.value)
        try:
            animation_format = AnimationFormat(str(value))
            defaults = AnimationSettings.defaults(animation_format)
            choices = AnimationSettings(
                animation_format,
                int(self._stored("fps", defaults.fps)),
                int(self._stored("width", defaults.width)),
                int(self._stored("height", defaults.height)),
                self._stored("speed", defaults.speed),
                self._stored_flag("caption", defaults.caption),
                self._stored_flag("delta_plot", defaults.delta_plot),
            )
        except (TypeError, ValueError):
            return AnimationSettings()
        return choices if not choices.problem() else AnimationSettings.defaults(animation_format)

    def _stored(self, key: str, default: float) -> float:
        """A number the settings file keeps as text; ValueError if it is not one."""
        return float(str(self.settings.value(_SETTINGS_KEY + key, default)))

    def _stored_flag(self, key: str, default: bool) -> bool:
        """A yes/no the settings file keeps as text ("true", "false"); ValueError if it is neither."""
        value = str(self.settings.value(_SETTINGS_KEY + key, default)).lower()
        if value not in ("true", "false"):
            raise ValueError(f"{key} is {value!r}")
        return value == "true"

    def frame_extras(self) -> FrameExtras:
        """What exported frames show besides the canvas: the animation dialog's last caption and δ plot choices."""
        choices = self.last_choices()
        return FrameExtras(choices.caption, choices.delta_plot)

    def _remember(self, choices: AnimationSettings) -> None:
        for key, value in (
            ("format", choices.format.value),
            ("fps", choices.fps),
            ("width", choices.width),
            ("height", choices.height),
            ("speed", choices.speed),
            ("caption", choices.caption),
            ("delta_plot", choices.delta_plot),
        ):
            self.settings.setValue(_SETTINGS_KEY + key, value)

    def start(self) -> bool:
        """Open the dialog for the run in focus (or the last); True when it opened (the export follows its Export…)."""
        run = self.model.run_to_animate()
        if run is None:
            self.messages.info("No run to export as an animation yet: Run something first.")
            return False
        if self.model.is_running or self.model.work is not None:
            self.messages.info("Wait for the run, export or replay going on to end (or Cancel it), then export.")
            return False
        missing = missing_by_format()
        if len(missing) == len(AnimationFormat):
            self.messages.info(
                "Cannot export animations: " + "; ".join(missing_note(*entry) for entry in missing.items())
            )
            return False
        dialog = AnimationDialog(run.number, run.result.t, self.last_choices(), missing, self.parent)
        self.dialog = show_export_dialog(dialog, lambda: self._chosen(run, dialog.settings()), self._forget_dialog)
        return True

    def _forget_dialog(self) -> None:
        self.dialog = None

    def _ask_path(self, run: Run, choices: AnimationSettings) -> str:
        info = FORMATS[choices.format]
        folder = self.folders.last(FileKind.ANIMATION)
        path, _ = QFileDialog.getSaveFileName(
            self.parent,
            "Export animation",
            str(folder / f"twolink-run{run.number}{info.suffix}"),
            f"{info.label} (*{info.suffix});;All files (*)",
        )
        return path

    def _chosen(self, run: Run, choices: AnimationSettings) -> None:
        """The dialog's Export…: ask where, then write in slices from the event loop."""
        path = self._ask_path(run, choices)
        if not path:
            return
        self.folders.remember(FileKind.ANIMATION, Path(path).parent)
        if self.model.is_running or self.model.work is not None:
            # Checked again after the dialogs: one piece of long work at a time.
            self.messages.info("Wait for the run, export or replay going on to end (or Cancel it), then export.")
            return
        target, animation_format = target_path(path, choices.format)
        if animation_format is not choices.format:
            # The typed suffix chose the format: the same rate, size and speed, if that format takes them.
            changed = replace(choices, format=animation_format)
            if changed.problem():
                self.messages.info(f"Not exported: {changed.problem()}")
                return
            choices = changed
        self._remember(choices)
        export = AnimationExport(target, run, choices, self.clock, self.long_work)
        self.export = export

        def ended(written: Path | None, error: SimulationError | None) -> None:
            self.export = None
            if error is not None:
                self.messages.error(error)
            elif written is None:
                self.messages.info("Animation export cancelled: nothing was written (an earlier file is unchanged).")
            else:
                self.messages.info(export.summary(written))

        try:
            self.long_work.start_sliced(export, ended, f"Exporting {FORMATS[choices.format].label.split()[0]}")
        except SimulationError as error:
            self.export = None
            self.messages.error(error)
