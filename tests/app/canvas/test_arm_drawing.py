"""The canvas draws an arm as the polyline of its joint positions (``core.ArmModel.joint_positions``)."""

from __future__ import annotations

import numpy as np
import pytest

from core import Arm
from tests.app.helpers import run_given_at_once, with_a_tool
from tests.common import ARM


@pytest.fixture
def tool_arm(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(Arm, "joint_positions", with_a_tool)


def drawn_links(canvas) -> np.ndarray:
    x, y = canvas.links.getData()
    return np.column_stack((x, y))


def test_a_pose_is_drawn_through_every_joint_the_arm_has(make_window, tool_arm):
    canvas = make_window().canvas
    canvas.show_pose(ARM, 0.3, -1.1)
    drawn = drawn_links(canvas)
    assert drawn.shape == (4, 2)
    np.testing.assert_array_equal(drawn, with_a_tool(ARM, 0.3, -1.1))
    np.testing.assert_allclose(drawn[2], ARM.forward(0.3, -1.1), rtol=0, atol=1e-15)


def test_the_default_arm_is_drawn_base_elbow_tip(make_window):
    canvas = make_window().canvas
    canvas.show_pose(ARM, 0.3, -1.1)
    assert drawn_links(canvas).tolist() == [[0.0, 0.0], list(ARM.elbow_position(0.3)), list(ARM.forward(0.3, -1.1))]


def test_a_finished_run_shows_its_arm_where_it_ended(make_window, tool_arm):
    window = make_window()
    run_given_at_once(window)
    result = window.model.runs[-1].result
    assert window.canvas.links.isVisible()
    np.testing.assert_array_equal(drawn_links(window.canvas), with_a_tool(ARM, result.q1[-1], result.q2[-1]))
