"""devlearn: Mugan & Kuipers' undirected developmental learner on today's stack."""

import os

# Nothing here renders; without this dm_control probes GLFW and warns on headless machines.
os.environ.setdefault("MUJOCO_GL", "disable")

__version__ = "0.1.0"
