"""The worked examples in the core's docstrings run and give what they say."""

from __future__ import annotations

import doctest
import importlib
import pkgutil

import pytest

import core

# Every module of the core, so a new one's examples are run without editing this list.
MODULES = sorted(f"core.{info.name}" for info in pkgutil.iter_modules(core.__path__))


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name: str) -> None:
    module = importlib.import_module(name)
    failures, attempted = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
    assert failures == 0


def test_kinematics_functions_have_worked_examples() -> None:
    from core import Arm

    for method in (Arm.forward, Arm.jacobian, Arm.inverse, Arm.reachable, Arm.conditioning, Arm.joint_positions):
        assert method.__doc__ is not None and ">>>" in method.__doc__, method.__name__
