"""Tasks over Gymnasium's Acrobot-v1, written in the spec language over its observation
(cos θ1, sin θ1, cos θ2, sin θ2, ω1, ω2): no Python callable for ``variables``.

The tip of the second link, with the links of length 1 hanging from the origin, is at height
``-cos θ1 - cos(θ1 + θ2)`` (Acrobot's own goal is that height above 1) and at
``x = sin θ1 + sin(θ1 + θ2)``; with the angle-sum identities both are polynomials of the
observation: ``cos(θ1 + θ2) = c1 c2 - s1 s2``, ``sin(θ1 + θ2) = s1 c2 + c1 s2``.

- ``LEFT_THEN_HIGH``: swing the tip out to the left, then up above 1.
- ``RIGHT_THEN_HIGH_AVOIDING_LEFT``: the same from the right, never to the left before the
  right (the task with an avoid part of issue 29).
- ``HIGH``: Acrobot's own goal as a task.
"""

from __future__ import annotations

_COMMON = """
var c1, s1, c2, s2, w1, w2;
pred high = -c1 - (c1 * c2 - s1 * s2) > 1;          // the tip above 1 (Acrobot's goal)
pred left = s1 + (s1 * c2 + c1 * s2) < -1;           // the tip out to the left
pred right = s1 + (s1 * c2 + c1 * s2) > 1;           // and to the right
"""

LEFT_THEN_HIGH = _COMMON + "task main = F (left & F high);\n"
RIGHT_THEN_HIGH_AVOIDING_LEFT = _COMMON + "task main = F (right & F high) & (!left U right);\n"
HIGH = _COMMON + "task main = F high;\n"

#: The vars are the observation's components, in order.
VARIABLES = {"c1": 0, "s1": 1, "c2": 2, "s2": 3, "w1": 4, "w2": 5}

#: The tasks by name.
TASKS = {"left_then_high": LEFT_THEN_HIGH, "right_then_high_avoiding_left": RIGHT_THEN_HIGH_AVOIDING_LEFT, "high": HIGH}
