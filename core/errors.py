"""The error codes of twolink: one exception class per code, each carrying a message a user can act on."""

from __future__ import annotations

from typing import Any, ClassVar

from core.vocabulary import RunStatus


class SimulationError(Exception):
    """Base of every error the public API raises on bad input or a failed run.

    ``code`` is the original package's identifier (``"POINT_NOT_REACHABLE_ERROR"``),
    ``message`` a sentence for the user, and ``partial`` the run computed up to the
    failure (a :class:`core.results.RunResult`, possibly empty) or ``None`` when the
    error happened before a run existed.
    """

    code: ClassVar[str] = "SIMULATION_ERROR"

    def __init__(self, message: str, partial: Any = None) -> None:
        super().__init__(message)
        self.message = message
        # A RunResult or None. Typed Any: naming RunResult here would make errors and results
        # import each other (results raises these errors), a cycle tests/test_architecture.py refuses.
        self.partial: Any = partial

    def __str__(self) -> str:
        return f"{self.code}: {self.message}"


class ArgError(SimulationError):
    """A parameter is missing, of the wrong type or out of range."""

    code = RunStatus.ARG_ERROR


class ArgValueError(ArgError, ValueError):
    """An ARG_ERROR that is a ValueError too, for calls that raised ValueError before the one number gate.

    (Columns of different lengths, run numbers that do not match the runs, a CSV writer used after it closed.)
    """


class ModeError(SimulationError):
    """The simulation mode is unknown, or does not go with the plot mode."""

    code = RunStatus.MODE_ERROR


class PlotModeError(SimulationError):
    """The plot mode is unknown."""

    code = RunStatus.PLOT_MODE_ERROR


class FirstPointNotReachableError(SimulationError):
    """The first reference point lies outside the reachable ring."""

    code = RunStatus.FIRST_POINT_NOT_REACHABLE_ERROR


class InfiniteSignalError(SimulationError):
    """The reference contains NaN or an infinite value."""

    code = RunStatus.INFINITE_SIGNAL_ERROR


class InvalidInputSizeError(SimulationError):
    """The reference samples do not have the length the time grid needs."""

    code = RunStatus.INVALID_INPUT_SIZE_ERROR


class InvalidStructError(SimulationError):
    """A simulation description (the original's struct) lacks fields or has wrong ones."""

    code = RunStatus.INVALID_STRUCT_ERROR


class PointNotReachableError(SimulationError):
    """A reference point met during the run lies outside the reachable ring."""

    code = RunStatus.POINT_NOT_REACHABLE_ERROR


class MaxSpeedExceededError(SimulationError):
    """The reference moves faster than vmax on one axis."""

    code = RunStatus.MAX_SPEED_EXCEEDED_ERROR


class SingularConfigurationError(SimulationError):
    """The Jacobian became (numerically) singular or a value stopped being finite."""

    code = RunStatus.SINGULAR_CONFIGURATION_ERROR


class UnstableIntegrationError(SimulationError):
    """The integration diverged: gain K times the step h is beyond the solver's stability limit."""

    code = RunStatus.UNSTABLE_INTEGRATION_ERROR


class ExpressionError(SimulationError):
    """A typed expression for x(t) or y(t) is not valid or uses something not allowed."""

    code = RunStatus.EXPRESSION_ERROR


class FileFormatError(SimulationError):
    """A file was read but its content is not in the expected format."""

    code = RunStatus.FILE_FORMAT_ERROR


class FileError(SimulationError):
    """A file could not be read or written (missing, permission, disk full)."""

    code = RunStatus.FILE_ERROR


class DeletedFigureError(SimulationError):
    """The window a scripted run was using was closed before the run could use it."""

    code = RunStatus.DELETED_FIGURE_ERROR


ERROR_CLASSES: dict[str, type[SimulationError]] = {
    cls.code: cls
    for cls in (
        ArgError,
        ModeError,
        PlotModeError,
        FirstPointNotReachableError,
        InfiniteSignalError,
        InvalidInputSizeError,
        InvalidStructError,
        PointNotReachableError,
        MaxSpeedExceededError,
        SingularConfigurationError,
        UnstableIntegrationError,
        ExpressionError,
        FileFormatError,
        FileError,
        DeletedFigureError,
    )
}
