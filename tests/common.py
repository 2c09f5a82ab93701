"""What many tests share: the panel's default arm."""

from __future__ import annotations

from core import Arm

#: The panel's default arm (l1 = 1 m, l2 = 0.8 m: the ring 0.2 m < r < 1.8 m), the report's.
ARM = Arm(1.0, 0.8)
