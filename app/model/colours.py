"""The colour of each run, fixed by its number: the same in the runs table, on the canvas and in the time plots."""

from __future__ import annotations

RGB = tuple[int, int, int]

#: Okabe and Ito's colour-blind-safe palette without its yellow (unreadable on white) and black (the
#: ring and the axes). Red stays free for references.
RUN_PALETTE: tuple[RGB, ...] = (
    (0, 114, 178),  # blue
    (230, 159, 0),  # orange
    (0, 158, 115),  # bluish green
    (204, 121, 167),  # reddish purple
    (86, 180, 233),  # sky blue
    (213, 94, 0),  # vermillion
    (120, 120, 120),  # grey
)
COLOUR_NAMES: tuple[str, ...] = ("blue", "orange", "green", "purple", "sky blue", "vermillion", "grey")


def run_colour(number: int) -> RGB:
    """The colour of run ``number`` (1, 2, …), cycling through :data:`RUN_PALETTE`.

    Example:
        >>> run_colour(1), run_colour(8)
        ((0, 114, 178), (0, 114, 178))
    """
    return RUN_PALETTE[(number - 1) % len(RUN_PALETTE)]


def run_colour_name(number: int) -> str:
    """The colour of run ``number`` in words, for tooltips."""
    return COLOUR_NAMES[(number - 1) % len(COLOUR_NAMES)]


#: How far toward white a run's links are drawn on the canvas, so its trace stays visible under them.
LINK_LIGHTENING = 0.45


def lighter(colour: RGB, amount: float = LINK_LIGHTENING) -> RGB:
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


def link_colour(number: int) -> RGB:
    """The colour of run ``number``'s links on the canvas: its own colour, lighter."""
    return lighter(run_colour(number))
