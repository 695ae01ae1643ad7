"""Test-wide settings.

torch runs the CML's small matrix products on one thread: on this 2-core machine, shared with
other processes, a second intra-op thread makes an update ~20× slower (5 ms → 116 ms measured),
and it never helps at these sizes. The CLI does the same (``nlswarm_mj.app.cli``).

Hypothesis runs without its per-example deadline (200 ms by default): a deadline is a timed
assertion, and on a shared machine it fails for load, not for a bug. Speed is measured in
``bench/`` instead.
"""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import torch  # noqa: E402
from hypothesis import settings  # noqa: E402

torch.set_num_threads(1)

settings.register_profile("nlswarm", deadline=None)
settings.load_profile("nlswarm")
