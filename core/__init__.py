"""The simulation core of twolink: kinematics, references, the resolved-rate simulator and results. No Qt."""

from core.arm import Arm
from core.arm_model import ArmModel
from core.batch import simulate_batch
from core.errors import (
    ERROR_CLASSES,
    ArgError,
    DeletedFigureError,
    ExpressionError,
    FileError,
    FileFormatError,
    FirstPointNotReachableError,
    InfiniteSignalError,
    InvalidInputSizeError,
    InvalidStructError,
    MaxSpeedExceededError,
    ModeError,
    PlotModeError,
    PointNotReachableError,
    SimulationError,
    SingularConfigurationError,
    UnstableIntegrationError,
)
from core.inputs import CursorInput, ExpressionInput, SamplesInput, Stroke
from core.law import DampedLeastSquares, JacobianTranspose, Law, ResolvedRate, parse_law
from core.live import LiveSimulator
from core.reference import Reference, Violation, colon, sample_count
from core.results import COLUMNS, RunResult, SampleBlock
from core.results_csv import CsvWriter, read_csv, read_numbered_csv, write_csv
from core.simulator import DEFAULT_GAIN, Simulator, simulate
from core.start import StartPose
from core.summary import RunSummary, summarize
from core.version import __version__
from core.vocabulary import EdgePolicy, Elbow, Mode, PlotMode, RunStatus, Solver

__all__ = [
    "Arm",
    "ArmModel",
    "Reference",
    "Violation",
    "sample_count",
    "colon",
    "RunResult",
    "COLUMNS",
    "CsvWriter",
    "read_csv",
    "write_csv",
    "Simulator",
    "LiveSimulator",
    "simulate",
    "simulate_batch",
    "Law",
    "ResolvedRate",
    "DampedLeastSquares",
    "JacobianTranspose",
    "parse_law",
    "RunSummary",
    "summarize",
    "StartPose",
    "DEFAULT_GAIN",
    "Mode",
    "PlotMode",
    "Solver",
    "Elbow",
    "EdgePolicy",
    "RunStatus",
    "Stroke",
    "ExpressionInput",
    "SamplesInput",
    "CursorInput",
    "SampleBlock",
    "read_numbered_csv",
    "SimulationError",
    "ERROR_CLASSES",
    "ArgError",
    "ModeError",
    "PlotModeError",
    "FirstPointNotReachableError",
    "InfiniteSignalError",
    "InvalidInputSizeError",
    "InvalidStructError",
    "PointNotReachableError",
    "MaxSpeedExceededError",
    "SingularConfigurationError",
    "UnstableIntegrationError",
    "ExpressionError",
    "FileFormatError",
    "FileError",
    "DeletedFigureError",
    "__version__",
]
