"""The panel's control law: resolved rate, damped least squares with its λ, or the transpose law with its α (no Qt).

Each law's number is kept as the user typed it, as the start pose's are, so a field being
edited ("0.") or refused ("-1") stays on screen with its reason; :meth:`LawChoice.law` is
what core gets. Each law keeps its own number: switching to resolved rate and back finds λ
as it was. Checked by core's own constructors (:class:`core.law.DampedLeastSquares`,
:class:`core.law.JacobianTranspose`), so the panel refuses what a script or a session would.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from enum import StrEnum

from app.model.start_choice import parse_number
from core import ArgError, SimulationError
from core.checks import shown
from core.law import DampedLeastSquares, JacobianTranspose, Law, ResolvedRate


class LawKind(StrEnum):
    """Which control law the runs use; the values are the law's text form before its ``:``."""

    RESOLVED_RATE = "resolved-rate"
    DAMPED = "dls"
    TRANSPOSE = "transpose"


#: What each law is called in the panel, in LawKind's order.
LAW_LABELS: dict[LawKind, str] = dict(
    zip(LawKind, ("Resolved rate (J⁻¹)", "Damped least squares", "Jacobian transpose"), strict=True)
)
#: The objectName of each law's number field, its label and what it is.
FIELD_NAMES: dict[LawKind, str] = {LawKind.DAMPED: "dampingEdit", LawKind.TRANSPOSE: "alphaEdit"}
FIELD_LABELS: dict[str, str] = {"dampingEdit": "λ (m)", "alphaEdit": "α (1/m²)"}
FIELD_WHAT: dict[str, str] = {"dampingEdit": "the damping λ", "alphaEdit": "the transpose gain α"}
#: The panel's first values: λ = 5 cm, and an α whose α K |J|² h stays far inside RK4's limit at K = 10, h = 1 ms.
DEFAULT_DAMPING = "0.05"
DEFAULT_ALPHA = "20"
# Under parameters/ in QSettings.
SETTINGS_KEYS = ("law_kind", "law_damping", "law_alpha")


@dataclass(frozen=True)
class LawChoice:
    """The law chosen in the panel and the text of each law's number field."""

    kind: LawKind = LawKind.RESOLVED_RATE
    damping: str = DEFAULT_DAMPING
    alpha: str = DEFAULT_ALPHA

    def __post_init__(self) -> None:
        object.__setattr__(self, "kind", LawKind(self.kind))
        object.__setattr__(self, "damping", str(self.damping))
        object.__setattr__(self, "alpha", str(self.alpha))

    @classmethod
    def of(cls, law: Law | None) -> LawChoice:
        """The choice that makes ``law`` (``None``: resolved rate); numbers written so they read back bit for bit."""
        if isinstance(law, DampedLeastSquares):
            return cls(LawKind.DAMPED, damping=repr(law.damping))
        if isinstance(law, JacobianTranspose):
            return cls(LawKind.TRANSPOSE, alpha=repr(law.alpha))
        return cls()

    def texts(self) -> dict[str, str]:
        """The text of each number field, by objectName."""
        return {FIELD_NAMES[LawKind.DAMPED]: self.damping, FIELD_NAMES[LawKind.TRANSPOSE]: self.alpha}

    def law(self) -> Law | None:
        """The chosen law, or ``None`` while its number is invalid (Run is refused then)."""
        try:
            return self.law_of(self.kind)
        except SimulationError:
            return None

    def law_of(self, kind: LawKind) -> Law:
        """The law ``kind`` with this choice's number for it; ARG_ERROR naming the field when the number is not one."""
        if kind is LawKind.RESOLVED_RATE:
            return ResolvedRate()
        name = FIELD_NAMES[kind]
        text = self.texts()[name]
        value = parse_number(text)
        if value is None:
            raise ArgError(f"{FIELD_WHAT[name]} must be a finite number, found {shown(text.strip())}.")
        law: Law = DampedLeastSquares(value) if kind is LawKind.DAMPED else JacobianTranspose(value)
        return law

    def problems(self) -> dict[str, str]:
        """The chosen law's field and why its number is refused, by objectName (the other law's is not checked)."""
        if self.kind is LawKind.RESOLVED_RATE:
            return {}
        try:
            self.law_of(self.kind)
        except SimulationError as error:
            return {FIELD_NAMES[self.kind]: _sentence(error.message)}
        return {}

    def every_law(self) -> tuple[Law, ...]:
        """Resolved rate, damped least squares and the transpose law, with this choice's λ and α (Compare the three
        laws); ARG_ERROR naming the law whose number is refused, the one not shown included, and where to fix it."""
        laws = []
        for kind in LawKind:
            try:
                laws.append(self.law_of(kind))
            except SimulationError as error:
                raise ArgError(
                    f"Compare the three laws runs {LAW_LABELS[kind].lower()} with the panel's number, and "
                    f"{error.message} Choose {LAW_LABELS[kind]} under Law to correct it."
                ) from None
        return tuple(laws)

    def settings(self) -> dict[str, str]:
        """The values QSettings keeps, under :data:`SETTINGS_KEYS`."""
        return dict(zip(SETTINGS_KEYS, (str(self.kind), self.damping, self.alpha), strict=True))

    @classmethod
    def from_settings(cls, value: Callable[[str, str], object]) -> LawChoice:
        """Read back :meth:`settings` through ``value(key, default)``; an unknown law is resolved rate."""
        default = cls().settings()
        texts = [str(value(key, default[key])) for key in SETTINGS_KEYS]
        kind = LawKind(texts[0]) if texts[0] in set(LawKind) else LawKind.RESOLVED_RATE
        return cls(kind, texts[1], texts[2])


def law_text(law: Law, digits: int = 6) -> str:
    """A run's law as its cell says it: ``resolved rate``, ``DLS λ = 0.05 m``, ``transpose α = 20`` (``digits``
    significant digits)."""
    if isinstance(law, DampedLeastSquares):
        return f"DLS λ = {law.damping:.{digits}g} m"
    if isinstance(law, JacobianTranspose):
        return f"transpose α = {law.alpha:.{digits}g}"
    return "resolved rate" if isinstance(law, ResolvedRate) else law.spec


#: How each built-in law turns the command u = ẋ* − Kδ into joint rates.
LAW_FORMULAS: dict[type, str] = {
    ResolvedRate: "dq/dt = J⁻¹u",
    DampedLeastSquares: "dq/dt = Jᵀ(JJᵀ + λ²I)⁻¹u",
    JacobianTranspose: "dq/dt = αJᵀu",
}


def law_line(law: Law | None) -> str:
    """``law`` in one line: its name and number, how it makes dq/dt of u, and that u is every law's (the law's terms;
    ``None``: a run that does not record its law).

    Example:
        >>> law_line(DampedLeastSquares(0.05))
        "DLS λ = 0.05 m: dq/dt = Jᵀ(JJᵀ + λ²I)⁻¹u, u = ẋ* − Kδ (every law's command)"
    """
    if law is None:
        return "The run does not record its law: u = ẋ* − Kδ is every law's command"
    name = law_text(law)
    formula = LAW_FORMULAS.get(type(law), "dq/dt from u")
    return f"{name[:1].upper()}{name[1:]}: {formula}, u = ẋ* − Kδ (every law's command)"


def _sentence(message: str) -> str:
    """Core's message with a capital first letter, as the panel's other reasons read."""
    return message[:1].upper() + message[1:]
