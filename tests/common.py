"""What many tests share: the repository's root and the panel's default arm."""

from __future__ import annotations

from pathlib import Path

from core import Arm

#: The checkout's top folder (pyproject.toml, resources/, the packages).
ROOT = Path(__file__).resolve().parents[1]

#: The panel's default arm (l1 = 1 m, l2 = 0.8 m: the ring 0.2 m < r < 1.8 m), the report's.
ARM = Arm(1.0, 0.8)
