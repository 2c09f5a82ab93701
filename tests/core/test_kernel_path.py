"""TWOLINK_KERNEL: which loops run the laws, its errors, and what a process without numba does (the same bits)."""

from __future__ import annotations

import hashlib
import shutil
import subprocess
import sys
import textwrap
import threading

import pytest

import core.kernel_path as kernel_path
from core import ArgError, Reference, Simulator, simulate
from core.kernel_path import KERNEL_VARIABLE, kernel_in_use
from core.results import COLUMNS
from tests.common import ARM, ROOT

WITHOUT_NUMBA = "import sys; sys.modules['numba'] = None  # as where numba is not installed\n"
RUN = textwrap.dedent(
    """
    import hashlib
    from core import Reference, simulate
    from core.results import COLUMNS
    from tests.common import ARM
    try:
        circle = Reference.from_expression("0.7*cos(10*t)", "0.7*sin(10*t)+0.01", 0.0, 0.6, 1e-3)
        run = simulate(ARM, circle, 100.0, solver="euler", start_offset=(0.02, 0.0), law="dls:0.05")
        print(hashlib.sha256(b"".join(getattr(run, name).tobytes() for name in COLUMNS)).hexdigest(), run.status)
    except Exception as error:
        print(type(error).__name__, error)
    """
)


def circle() -> Reference:
    return Reference.from_expression("0.7*cos(10*t)", "0.7*sin(10*t)+0.01", 0.0, 0.6, 1e-3)


def fingerprint() -> str:
    run = simulate(ARM, circle(), 100.0, solver="euler", start_offset=(0.02, 0.0), law="dls:0.05")
    return f"{hashlib.sha256(b''.join(getattr(run, name).tobytes() for name in COLUMNS)).hexdigest()} {run.status}"


def in_a_process(code: str, kernel: str | None) -> str:
    """What ``code`` prints in a fresh interpreter, TWOLINK_KERNEL set to ``kernel`` (None: unset)."""
    environment = {"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"}
    if kernel is not None:
        environment[KERNEL_VARIABLE] = kernel
    done = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, env=environment, capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stderr
    return done.stdout.strip()


@pytest.mark.parametrize("value", ["fast", "numba", "1"])
def test_an_unknown_kernel_is_arg_error_naming_the_variable(value: str, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(KERNEL_VARIABLE, value)
    with pytest.raises(ArgError, match=f"TWOLINK_KERNEL must be 'python' or 'compiled'.*found '{value}'"):
        simulate(ARM, circle(), 100.0)
    with pytest.raises(ArgError, match="TWOLINK_KERNEL must be"):
        kernel_in_use()


@pytest.mark.parametrize("value", ["python", " Python "])
def test_python_forces_the_python_loops(value: str, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(KERNEL_VARIABLE, value)
    assert Simulator(ARM, circle(), 100.0).compiled is None
    assert kernel_in_use() == "Python (TWOLINK_KERNEL=python)"


def test_compiled_or_unset_use_the_compiled_kernels(monkeypatch: pytest.MonkeyPatch) -> None:
    pytest.importorskip("numba")
    for value in ("compiled", ""):
        monkeypatch.setenv(KERNEL_VARIABLE, value)
        assert Simulator(ARM, circle(), 100.0).compiled is not None
        assert kernel_in_use().startswith("compiled (numba ")


def test_without_numba_the_python_loops_give_the_same_bits(monkeypatch: pytest.MonkeyPatch) -> None:
    """Unset, a process without numba runs the laws in Python, and says so; its run is this one's to the bit."""
    monkeypatch.setenv(KERNEL_VARIABLE, "python")
    assert in_a_process(WITHOUT_NUMBA + RUN, None) == fingerprint()
    said = in_a_process(WITHOUT_NUMBA + "from core.kernel_path import kernel_in_use; print(kernel_in_use())", None)
    assert said.startswith("Python (the compiled kernels cannot be used: numba is not installed")


def test_compiled_without_numba_fails_loudly_saying_why() -> None:
    said = in_a_process(WITHOUT_NUMBA + RUN, "compiled")
    assert said.startswith("ArgError ARG_ERROR: TWOLINK_KERNEL=compiled, but the compiled kernels cannot be used: ")
    assert "numba is not installed" in said and "Install numba, or unset TWOLINK_KERNEL" in said


class GatedKernels(kernel_path._CompiledKernels):
    """The kernels, loaded only once the test opens the gate: a compilation under way for as long as it wants."""

    def __init__(self) -> None:
        super().__init__()
        self.gate = threading.Event()
        self.loads = 0

    def load(self) -> None:
        self.loads += 1
        assert self.gate.wait(60)
        super().load()


@pytest.fixture
def gated(monkeypatch: pytest.MonkeyPatch) -> GatedKernels:
    pytest.importorskip("numba")
    kernels = GatedKernels()
    monkeypatch.setattr(kernel_path, "_KERNELS", kernels)
    monkeypatch.setenv(KERNEL_VARIABLE, "")
    yield kernels
    kernels.gate.set()
    if kernels.loads:
        kernels.wait()


def test_runs_take_the_python_loops_while_the_kernels_compile(gated: GatedKernels) -> None:
    kernel_path.compile_in_background()
    kernel_path.compile_in_background()  # once per process
    assert kernel_path.compiled_kernels() is None and Simulator(ARM, circle(), 100.0).compiled is None
    assert kernel_in_use() == "Python while the compiled kernels are being compiled"
    gated.gate.set()
    gated.wait()
    assert gated.loads == 1 and kernel_path.compiled_kernels() is not None
    assert Simulator(ARM, circle(), 100.0).compiled is not None


def test_compiled_runs_wait_for_the_kernels_being_compiled(gated: GatedKernels, monkeypatch) -> None:
    monkeypatch.setenv(KERNEL_VARIABLE, "compiled")
    kernel_path.compile_in_background()
    found: list[object] = []
    waiting = threading.Thread(target=lambda: found.append(kernel_path.compiled_kernels()))
    waiting.start()
    waiting.join(0.2)
    assert waiting.is_alive() and not found  # it waits for them
    gated.gate.set()
    waiting.join(60)
    assert found and found[0] is not None


def test_the_python_path_compiles_nothing_in_the_background(gated: GatedKernels, monkeypatch) -> None:
    monkeypatch.setenv(KERNEL_VARIABLE, "python")
    kernel_path.compile_in_background()
    assert gated.loads == 0 and not gated.loading


def test_a_read_only_install_caches_kernels_in_the_users_folder(tmp_path) -> None:
    """numba caches beside the package where it can write, else in the user's cache folder (a read-only install)."""
    pytest.importorskip("numba")
    package = tmp_path / "install"
    shutil.copytree(ROOT / "core", package / "core", ignore=shutil.ignore_patterns("__pycache__"))
    (package / "core" / "__pycache__").write_text("not a folder: nothing can be written beside the package")
    code = RUN.replace("from tests.common import ARM", "from core import Arm; ARM = Arm(1.0, 0.8)")
    environment = {"PYTHONPATH": str(package), "PATH": "/usr/bin:/bin", "XDG_CACHE_HOME": str(tmp_path / "cache")}
    environment |= {KERNEL_VARIABLE: "compiled", "PYTHONDONTWRITEBYTECODE": "1"}
    done = subprocess.run(
        [sys.executable, "-c", code], cwd=tmp_path, env=environment, capture_output=True, text=True, timeout=600
    )
    assert done.returncode == 0 and done.stdout.strip() == fingerprint(), done.stdout + done.stderr
    assert list((tmp_path / "cache" / "numba").glob("**/compiled.inline_euler-*.nbi"))


def test_with_no_cache_folder_the_kernels_still_compile(monkeypatch: pytest.MonkeyPatch) -> None:
    numba = pytest.importorskip("numba")
    from core.compiled import _compiled

    real_njit = numba.njit

    def no_folder(*arguments, cache: bool = False, **options):
        if cache:
            raise RuntimeError("cannot cache function 'twice': no locator available for file 'here.py'")
        return real_njit(*arguments, **options)

    monkeypatch.setattr(numba, "njit", no_folder)
    twice = _compiled("float64(float64)")(lambda x: 2.0 * x)
    assert twice(1.5) == 3.0 and twice.signatures
