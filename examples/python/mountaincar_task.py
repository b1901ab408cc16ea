"""The task over MountainCar-v0's observation (position, velocity) used by sb3_foreign.py
and scripted_mountaincar.py: swing back past -0.9, then reach the flag at 0.45."""

SPEC = """
var pos, vel;
pred back = pos < -0.9;
pred flag = pos > 0.45;
task swing = F back;
task climb = F flag;
task main = F (swing & F climb);
"""
