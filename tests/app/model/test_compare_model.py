"""The Qt-free side of comparing runs: each run's colour from its number, and the runs table's parameter columns."""

from __future__ import annotations

import itertools

import pytest

import core
from app.model.colours import COLOUR_NAMES, RUN_PALETTE, lighter, link_colour, run_colour, run_colour_name
from app.model.run_columns import COLUMN_KEYS, PARAMETER_COLUMNS, UNKNOWN, ShownColumns, parameter_cell, start_text
from app.model.runs import RunList
from core.session import RunRecord, replay_run
from core.start import StartPose


def relative_luminance(rgb: tuple[int, int, int]) -> float:
    """WCAG's relative luminance of an sRGB colour."""
    channels = [c / 255 for c in rgb]
    linear = [c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4 for c in channels]
    return 0.2126 * linear[0] + 0.7152 * linear[1] + 0.0722 * linear[2]


def test_a_runs_colour_is_fixed_by_its_number_and_cycles():
    """Through a palette of 6 to 10 named colours; neighbours in the table never share one."""
    size = len(RUN_PALETTE)
    assert 6 <= size <= 10
    assert [run_colour(n) for n in range(1, size + 1)] == list(RUN_PALETTE)
    assert [run_colour_name(n) for n in range(1, size + 1)] == list(COLOUR_NAMES)
    for number in range(1, 40):
        assert run_colour(number) == run_colour(number + size)
        assert run_colour_name(number) == run_colour_name(number + size)
    # Neighbours in the table never share a colour.
    assert all(run_colour(n) != run_colour(n + 1) for n in range(1, 40))


def test_the_palette_is_readable_on_white_and_apart_from_red():
    """No two colours nearly alike, and the first five far from the references' red."""
    white = relative_luminance((255, 255, 255))
    for name, rgb in zip(COLOUR_NAMES, RUN_PALETTE, strict=True):
        # Every colour stands out from the white canvas at least as much as a mid grey line does (WCAG 3:1 is text).
        assert (white + 0.05) / (relative_luminance(rgb) + 0.05) >= 1.9, name
    # No two nearly alike (the closest, orange and vermillion, differ by 82 in red + green + blue), and the
    # first five far from the references' red.
    for (name_a, a), (name_b, b) in itertools.combinations(zip(COLOUR_NAMES, RUN_PALETTE, strict=True), 2):
        assert sum(abs(x - y) for x, y in zip(a, b, strict=True)) >= 80, (name_a, name_b)
    red = (220, 20, 20)
    for number in range(1, 6):
        assert sum(abs(x - y) for x, y in zip(run_colour(number), red, strict=True)) >= 150, number
    assert len(set(COLOUR_NAMES)) == len(RUN_PALETTE)


def test_links_are_the_runs_colour_made_lighter():
    assert lighter((0, 100, 200), 0.5) == (128, 178, 228)
    assert lighter((10, 20, 30), 0.0) == (10, 20, 30) and lighter((10, 20, 30), 1.0) == (255, 255, 255)
    for number in range(1, len(RUN_PALETTE) + 1):
        base, light = run_colour(number), link_colour(number)
        assert all(b <= li <= 255 for b, li in zip(base, light, strict=True))
        assert relative_luminance(light) > relative_luminance(base)


def test_start_poses_are_told_in_a_few_words():
    assert start_text(None) == "on path"
    assert start_text(StartPose(offset=(0.05, -0.02))) == "offset (0.05, -0.02)"
    assert start_text(StartPose(q=(1.5707963, -0.785398))) == "q (1.571, -0.7854)"
    # The widest text the column is sized for is at least as wide as a typical one.
    start = next(column for column in PARAMETER_COLUMNS if column.key == "start")
    assert len(start.widest) >= len(start_text(StartPose(offset=(-0.12345, -0.12345))))


def test_each_column_tells_the_runs_parameter_or_a_dash():
    """A run without parameters (not made from a record) shows a dash in every column."""
    record = RunRecord.given(
        "0.6*cos(t)", "0.6*sin(t)", 0.0, 0.1, l1=1.2, l2=0.7, vmax=0.5, h=0.002, gain=25, solver="euler",
        start=StartPose(q=(0.9, -1.6)),
    )  # fmt: skip
    runs = RunList()
    made = runs.add(replay_run(record), record)
    reference = core.Reference.from_expression("0.6*cos(t)", "0.6*sin(t)", 0.0, 0.1, 0.01)
    from_csv = runs.add(core.simulate(core.Arm(1.0, 0.8), reference, vmax=1.0))
    texts = {column.key: parameter_cell(made, column) for column in PARAMETER_COLUMNS}
    assert texts == {
        "law": "resolved rate", "solver": "Euler", "gain": "25", "h": "0.002", "vmax": "0.5", "l1": "1.2", "l2": "0.7",
        "start": "q (0.9, -1.6)",
    }  # fmt: skip
    assert {parameter_cell(from_csv, column) for column in PARAMETER_COLUMNS} == {UNKNOWN}


@pytest.mark.parametrize(
    ("law", "text"),
    [("resolved-rate", "resolved rate"), ("dls:0.05", "DLS λ = 0.05 m"), ("transpose:20", "transpose α = 20")],
)
def test_the_law_column_names_the_law_and_its_parameter(law: str, text: str):
    record = RunRecord.given("0.6*cos(t)", "0.6*sin(t)", 0.0, 0.1, l1=1.0, l2=0.8, vmax=1.0, h=0.01, law=law)
    run = RunList().add(replay_run(record), record)
    column = next(column for column in PARAMETER_COLUMNS if column.key == "law")
    assert parameter_cell(run, column) == text
    assert len(column.widest) >= len(parameter_cell(run, column))


def test_shown_columns_keep_the_menus_order_and_tell_their_place():
    """Showing or hiding a column twice does nothing; an unknown column is a ValueError naming them all."""
    columns = ShownColumns()
    inserted: list[int] = []
    removed: list[int] = []
    columns.inserted.connect(inserted.append)
    columns.removed.connect(removed.append)
    columns.set_shown("start", True)
    columns.set_shown("solver", True)
    columns.set_shown("h", True)
    columns.set_shown("h", True)  # already shown: nothing happens
    assert columns.keys == ("solver", "h", "start")
    assert inserted == [0, 0, 1]
    columns.set_shown("h", False)
    columns.set_shown("gain", False)  # not shown: nothing happens
    assert columns.keys == ("solver", "start") and removed == [1]
    assert columns.is_shown("start") and not columns.is_shown("h")
    with pytest.raises(ValueError, match="No parameter column 'colour': the columns are law, solver, gain"):
        columns.set_shown("colour", True)


def test_the_shown_columns_go_to_the_settings_and_back():
    columns = ShownColumns()
    assert columns.to_setting() == ""
    columns.show_only(["l2", "gain"])
    assert columns.to_setting() == "gain,l2"
    again = ShownColumns()
    again.show_only(ShownColumns.keys_in_setting(columns.to_setting()))
    assert again.keys == ("gain", "l2")
    # What a settings file may hold instead: a list (one written by hand), nothing, or something else.
    assert ShownColumns.keys_in_setting(["vmax", " l1 "]) == ["vmax", "l1"]
    assert ShownColumns.keys_in_setting("") == []
    assert ShownColumns.keys_in_setting(None) == []
    assert ShownColumns.keys_in_setting(12) == []
    assert ShownColumns.keys_in_setting("gain,colour,,start") == ["gain", "start"]
    assert set(COLUMN_KEYS) == {"law", "solver", "gain", "h", "vmax", "l1", "l2", "start"}
