"""Each run's colour, fixed by its number for its whole life, wherever it is drawn (no Qt)."""

from __future__ import annotations

Rgb = tuple[int, int, int]

#: Okabe and Ito's colour-blind-safe palette, without its yellow (too pale to read on white), blue first
#: as the window drew a run before runs had colours. Vermillion comes late: it is near the references' red.
RUN_PALETTE: tuple[tuple[str, Rgb], ...] = (
    ("blue", (0, 114, 178)),
    ("orange", (230, 159, 0)),
    ("bluish green", (0, 158, 115)),
    ("reddish purple", (204, 121, 167)),
    ("sky blue", (86, 180, 233)),
    ("black", (0, 0, 0)),
    ("vermillion", (213, 94, 0)),
)
#: How far toward white a run's links are drawn, so its trace stays visible under them.
LINK_LIGHTENING = 0.45


def _entry(number: int) -> tuple[str, Rgb]:
    # Numbers start at 1; run 1 takes the first colour and run 8 takes it again.
    return RUN_PALETTE[(number - 1) % len(RUN_PALETTE)]


def run_colour(number: int) -> Rgb:
    """The colour of run ``number`` as (red, green, blue), 0 to 255.

    Example:
        >>> run_colour(1), run_colour(2), run_colour(1 + len(RUN_PALETTE))
        ((0, 114, 178), (230, 159, 0), (0, 114, 178))
    """
    return _entry(number)[1]


def run_colour_name(number: int) -> str:
    """The name of run ``number``'s colour, for tooltips: ``"orange"``."""
    return _entry(number)[0]


def lighter(colour: Rgb, amount: float = LINK_LIGHTENING) -> Rgb:
    """``colour`` moved ``amount`` (0 to 1) of the way toward white.

    Example:
        >>> lighter((0, 100, 200), 0.5)
        (128, 178, 228)
    """
    return (
        round(colour[0] + (255 - colour[0]) * amount),
        round(colour[1] + (255 - colour[1]) * amount),
        round(colour[2] + (255 - colour[2]) * amount),
    )


def link_colour(number: int) -> Rgb:
    """The colour of run ``number``'s links: its own colour, lighter."""
    return lighter(run_colour(number))
