"""The tasks over MountainCar-v0's observation (position, velocity) used by sb3_foreign.py and
scripted_mountaincar.py.

- ``SPEC`` (the default): first pump the car's mechanical energy up to what it takes to swing
  back past -0.9, then reach the flag at 0.45. The energy is written in the spec language
  (``sin`` and ``^``, issue 27) over the observation's two components; until the language had
  them it was a var ``e`` computed by a Python callable, 3 µs a step.
- ``SPEC_POSITION`` (the first version): first swing back past -0.9, then reach the flag, both
  over the position alone; with it PPO reaches the flag from 0.24 of the starting positions
  (see sb3_foreign.py).

MountainCar's dynamics are ``vel += (action - 1) * 0.001 - 0.0025 * cos(3 * pos)``: gravity
``g = 0.0025`` on a track of height ``sin(3 * pos) / 3``. The car's mechanical energy over
``g``, in units of that height, is ``e = sin(3 * pos) / 3 + vel**2 / (2 * g)``: the height it
could coast to. It changes only by the engine's work (0.4 per unit of distance pushed along the
motion, less when pushed against it) and at the left wall, which stops the car. (The
environment integrates in discrete steps, so ``e`` is conserved only approximately when the
engine is off.) ``e_back`` is the height of the track at -0.9: a car with ``e > e_back`` can
reach -0.9 on the left slope.
"""

from __future__ import annotations

SPEC = """
var pos, vel;
const g = 0.0025;                                     // MountainCar-v0's gravity
const e_back = sin(3 * -0.9) / 3;                     // the track's height at pos = -0.9
pred charged = sin(3 * pos) / 3 + vel ^ 2 / (2 * g) > e_back;   // energy to swing back past -0.9
pred flag = pos > 0.45;
task swing = F charged;
task climb = F flag;
task main = F (swing & F climb);
"""

SPEC_POSITION = """
var pos, vel;
pred back = pos < -0.9;
pred flag = pos > 0.45;
task swing = F back;
task climb = F flag;
task main = F (swing & F climb);
"""

#: Both specs' vars are observation components.
VARIABLES = {"pos": 0, "vel": 1}

#: The tasks by name: (spec, variables for the wrapper).
TASKS = {"energy": (SPEC, VARIABLES), "position": (SPEC_POSITION, VARIABLES)}
