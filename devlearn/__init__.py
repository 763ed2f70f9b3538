"""devlearn: Mugan & Kuipers' undirected developmental learner on today's stack."""

import os

# Nothing here renders; without this dm_control probes GLFW and warns on headless machines.
os.environ.setdefault("MUJOCO_GL", "disable")

import torch  # noqa: E402

# Every tensor here is small (a few hundred elements): one intra-op thread is fastest, and
# several processes (a sweep) would otherwise fight over the cores.
torch.set_num_threads(int(os.environ.get("DEVLEARN_TORCH_THREADS", "1")))

__version__ = "0.1.0"
