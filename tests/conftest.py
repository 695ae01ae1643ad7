"""Test-wide settings.

torch runs the CML's small matrix products on one thread: on this 2-core machine, shared with
other processes, a second intra-op thread makes an update ~20× slower (5 ms → 116 ms measured),
and it never helps at these sizes. The CLI does the same (``nlswarm_mj.app.cli``).
"""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import torch  # noqa: E402

torch.set_num_threads(1)
