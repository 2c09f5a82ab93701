"""The Study dialog's fields as text, without Qt: what was last run (kept between launches) or a study's own values.

A :class:`StudyForm` is what the dialog shows in its fields. :meth:`StudyForm.of_study` gives
the fields a study was made from (a range when its values are evenly spaced, else their
list), so choosing a study of the list, or opening a session, shows what it ran with;
:meth:`StudyForm.settings` and :meth:`StudyForm.from_settings` keep the last one run between
launches.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, fields, replace

from app.model.studies import DEFAULT_TOLERANCE, LABELS, METRIC_LABELS
from core.study import Study, linear_values

#: No second parameter: a study of one parameter, drawn as points (with one, a map).
NO_SECOND = ""


def number_text(value: float) -> str:
    """A float as the shortest text that reads back as it (``1`` for 1.0, ``0.001``).

    Example:
        >>> number_text(100.0), number_text(0.001), number_text(1 / 3)
        ('100', '0.001', '0.3333333333333333')
    """
    text = repr(float(value))
    return text[:-2] if text.endswith(".0") else text


def _range(values: tuple[float, ...]) -> tuple[str, str, str, str]:
    """``(start, stop, count, listed)`` of ``values``: a range when they are its values, else a list."""
    first, last, count = values[0], values[-1], len(values)
    if count >= 2 and linear_values(first, last, count) == values:
        return number_text(first), number_text(last), str(count), ""
    return number_text(first), number_text(last), str(count), ", ".join(number_text(value) for value in values)


@dataclass(frozen=True)
class StudyForm:
    """The dialog's fields: the parameter with its range (or list), the second parameter's range, metric, tolerance."""

    parameter: str = "gain"
    start: str = "1"
    stop: str = "100"
    count: str = "50"
    listed: str = ""
    second_parameter: str = NO_SECOND
    second_start: str = "0.001"
    second_stop: str = "0.03"
    second_count: str = "20"
    metric: str = "max_error"
    tolerance: str = DEFAULT_TOLERANCE

    @classmethod
    def of_study(cls, study: Study, metric: str) -> StudyForm:
        """The fields ``study`` was made from, with ``metric`` (the plot's choice, not the study's)."""
        start, stop, count, listed = _range(study.values)
        form = cls(study.parameter, start, stop, count, listed, metric=metric)
        if study.second_parameter is not None:
            second_start, second_stop, second_count, second_listed = _range(study.second_values)
            if second_listed:  # the dialog's second parameter takes a range only: its ends and count
                second_count = str(len(study.second_values))
            form = replace(
                form,
                second_parameter=study.second_parameter,
                second_start=second_start,
                second_stop=second_stop,
                second_count=second_count,
            )
        return replace(form, tolerance="" if study.tolerance is None else number_text(study.tolerance))

    def settings(self) -> dict[str, str]:
        """The fields by name, for the settings file."""
        return {entry.name: getattr(self, entry.name) for entry in fields(self)}

    @classmethod
    def from_settings(cls, values: Mapping[str, object]) -> StudyForm:
        """The fields a settings file kept; a value missing or not a known choice keeps its default."""
        defaults = cls()
        chosen = {}
        for entry in fields(cls):
            value = values.get(entry.name)
            if isinstance(value, str):
                chosen[entry.name] = value
        form = replace(defaults, **chosen)
        if form.parameter not in LABELS:
            form = replace(form, parameter=defaults.parameter)
        if form.second_parameter not in LABELS or form.second_parameter == form.parameter:
            form = replace(form, second_parameter=NO_SECOND)
        if form.metric not in METRIC_LABELS:
            form = replace(form, metric=defaults.metric)
        return form
