"""Batched-env throughput beside VMAS and MPE, all measured side by side in one run.

Run:  .venv/bin/python bench/bench_batched_env.py [--seconds S] [--repeats K] [--json PATH] [--md PATH]

Needs the optional ``bench`` extra (``vmas``, ``mpe2``): without them it says so and exits 2.
Every row steps 10 agents with discrete actions drawn uniformly at random in advance (the same
for every simulator, so that no policy is timed), and reports agent-steps per second (steps ×
envs × agents / time):

- ``nlswarm batched``: ``nlswarm_mj.batched_env`` (kinematic, gating on: the action masks are
  computed every step) at B = 1, 64, 1024 holonomic swarms, and 1024 mixed swarms; auto-reset,
  rewards and observations included (max_cycles 500);
- ``nlswarm single``: the kinematic PettingZoo parallel env (gating on), dict in, dict out;
- ``VMAS navigation``: ``vmas.make_env("navigation", num_envs=1024, device="cpu",
  continuous_actions=False, n_agents=10)`` (its default 12-ray lidar and collisions), with
  torch's default thread count and with one thread;
- ``MPE simple_spread``: ``mpe2.simple_spread_v4.parallel_env(N=10, continuous_actions=False)``,
  one env (MPE has no batch);
- ``MuJoCo rollout (bare)``: ``mujoco.rollout`` over B = 64 copies of the 10-holonomic swarm
  model, one control period (``substeps`` physics steps) per call, 2 threads, random actuator
  controls held per period, sensors (the rangefinders) off: the physics alone, no env, no
  contacts read, no lidar, no gating, an upper bound on what a batched MuJoCo backend could reach.

Clock: CPU time of the whole process by default (``time.process_time``; the machine is shared,
and CPU time counts the work done, all threads together), ``--clock wall`` for wall time. Each
row is measured ``--repeats`` times interleaved with the others, and the median is reported with
the load average before and after. The ratios to VMAS at 1024 envs are the figures to compare.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

N_AGENTS = 10
BATCHES = (1, 64, 1024)
VMAS_ENVS = 1024
ROLLOUT_COPIES = 64
EXIT_MISSING = 2
CLOCKS: dict[str, Callable[[], float]] = {"cpu": time.process_time, "wall": time.perf_counter}
RESULTS = Path(__file__).resolve().parent / "results"


def _rate(step: Callable[[int], None], agent_steps_per_call: int, seconds: float, clock) -> float:
    """Agent-steps per second of ``step(i)`` called until ``seconds`` of the clock have passed."""
    for i in range(3):  # warm up
        step(i)
    calls, start = 0, clock()
    while True:
        step(calls)
        calls += 1
        spent = clock() - start
        if spent >= seconds and calls >= 5:
            return calls * agent_steps_per_call / spent


def nlswarm_batched(num_envs: int, agent_types: str) -> tuple[Callable[[int], None], int]:
    import nlswarm_mj

    env = nlswarm_mj.batched_env(num_envs=num_envs, agent_types=agent_types, n_agents=N_AGENTS, seed=0)
    env.reset()
    rng = np.random.default_rng(0)
    actions = [rng.integers(0, env.n_actions, size=(num_envs, N_AGENTS)) for _ in range(64)]
    return (lambda i: env.step(actions[i % 64])), num_envs * N_AGENTS


def _parallel_stepper(env) -> tuple[Callable[[int], None], int]:
    """Steps of a PettingZoo parallel env with 5 discrete actions per agent, reset when it ends."""
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    actions = [dict(zip(env.possible_agents, rng.integers(0, 5, N_AGENTS).tolist())) for _ in range(64)]

    def step(i: int) -> None:
        if not env.agents:
            env.reset(seed=i)
        env.step(actions[i % 64])

    return step, N_AGENTS


def nlswarm_single() -> tuple[Callable[[int], None], int]:
    from nlswarm_mj.sim.env import parallel_env

    return _parallel_stepper(
        parallel_env(agent_types="holonomic", n_agents=N_AGENTS, backend="kinematic", max_cycles=500)
    )


def vmas_navigation(threads: int | None) -> tuple[Callable[[int], None], int]:
    import torch
    import vmas

    if threads is not None:
        torch.set_num_threads(threads)
    env = vmas.make_env(
        "navigation", num_envs=VMAS_ENVS, device="cpu", continuous_actions=False,
        n_agents=N_AGENTS, seed=0,
    )
    env.reset()
    g = torch.Generator().manual_seed(0)
    actions = [[torch.randint(0, 5, (VMAS_ENVS,), generator=g) for _ in range(N_AGENTS)] for _ in range(16)]
    return (lambda i: env.step(actions[i % 16])), VMAS_ENVS * N_AGENTS


def mpe_simple_spread() -> tuple[Callable[[int], None], int]:
    from mpe2 import simple_spread_v4

    return _parallel_stepper(simple_spread_v4.parallel_env(N=N_AGENTS, continuous_actions=False, max_cycles=500))


def mujoco_rollout() -> tuple[Callable[[int], None], int]:
    import mujoco
    from mujoco import rollout

    from nlswarm_mj.sim.backends.mujoco_backend import MujocoBackend
    from nlswarm_mj.sim.world import WorldConfig

    backend = MujocoBackend(WorldConfig(agent_types=("holonomic",) * N_AGENTS))
    backend.reset(np.random.default_rng(0))
    model = backend.model
    model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_SENSOR)  # the physics alone: an upper bound
    datas = [mujoco.MjData(model) for _ in range(2)]
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state = np.empty(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, backend.data, state, spec)
    states = np.tile(state, (ROLLOUT_COPIES, 1))
    rng = np.random.default_rng(0)
    lo, hi = model.actuator_ctrlrange[:, 0], model.actuator_ctrlrange[:, 1]
    controls = [
        np.repeat(rng.uniform(lo, hi, size=(ROLLOUT_COPIES, 1, model.nu)), backend.substeps, axis=1)
        for _ in range(16)
    ]
    runner = rollout.Rollout(nthread=2)
    out = {"states": states}

    def step(i: int) -> None:
        result_states, _ = runner.rollout(model, datas, out["states"], controls[i % 16], nstep=backend.substeps)
        out["states"] = result_states[:, -1]

    return step, ROLLOUT_COPIES * N_AGENTS


def _rows() -> list[tuple[str, dict, Callable[[], tuple[Callable[[int], None], int]]]]:
    rows = [
        (f"nlswarm batched, holonomic, B={b}", {"simulator": "nlswarm batched", "agent_type": "holonomic", "envs": b},
         lambda b=b: nlswarm_batched(b, "holonomic"))
        for b in BATCHES
    ]
    rows += [
        ("nlswarm batched, mixed, B=1024", {"simulator": "nlswarm batched", "agent_type": "mixed", "envs": 1024},
         lambda: nlswarm_batched(1024, "mixed")),
        ("nlswarm single env", {"simulator": "nlswarm single", "agent_type": "holonomic", "envs": 1}, nlswarm_single),
        ("VMAS navigation (torch default threads)", {"simulator": "VMAS navigation", "threads": "default", "envs": VMAS_ENVS},
         lambda: vmas_navigation(None)),
        ("VMAS navigation (1 torch thread)", {"simulator": "VMAS navigation", "threads": 1, "envs": VMAS_ENVS},
         lambda: vmas_navigation(1)),
        ("MPE simple_spread (mpe2)", {"simulator": "MPE simple_spread", "envs": 1}, mpe_simple_spread),
        ("MuJoCo rollout, bare physics, B=64", {"simulator": "MuJoCo rollout (bare)", "agent_type": "holonomic", "envs": ROLLOUT_COPIES},
         mujoco_rollout),
    ]
    return rows


def _missing() -> list[str]:
    missing = []
    for module in ("vmas", "mpe2"):
        try:
            __import__(module)
        except ImportError:
            missing.append(module)
    return missing


def _table(rows: list[dict], clock: str) -> str:
    vmas = max(r["agent_steps_per_s"] for r in rows if r["simulator"] == "VMAS navigation")
    head = f"| simulator | envs | agent-steps/s ({clock} time, median) | × best VMAS at 1024 envs |\n|---|---:|---:|---:|\n"
    return head + "".join(
        f"| {r['name']} | {r['envs']} | {r['agent_steps_per_s']:,.0f} | {r['agent_steps_per_s'] / vmas:.2f} |\n"
        for r in rows
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=3.0, help="clock seconds per measurement (3)")
    parser.add_argument("--repeats", type=int, default=3, help="measurements per row, interleaved (3)")
    parser.add_argument("--clock", choices=sorted(CLOCKS), default="cpu")
    parser.add_argument("--json", type=Path, default=RESULTS / "batched_env.json")
    parser.add_argument("--md", type=Path, default=RESULTS / "batched_env.md")
    args = parser.parse_args(argv)
    missing = _missing()
    if missing:
        print(
            f"missing {', '.join(missing)}: install the bench extra without letting pip touch torch, "
            "`.venv/bin/python -m pip install vmas mpe2 torch==2.13.0` (the torch pyproject.toml pins)",
            file=sys.stderr,
        )
        return EXIT_MISSING
    import warnings

    warnings.filterwarnings("ignore")
    import mujoco
    import torch

    clock = CLOCKS[args.clock]
    torch_threads = torch.get_num_threads()  # before the 1-thread VMAS row changes it
    load_before = os.getloadavg()
    rows = _rows()
    built = [(name, meta, make()) for name, meta, make in rows]
    rates: dict[str, list[float]] = {name: [] for name, _, _ in built}
    for _ in range(args.repeats):
        for name, _, (step, per_call) in built:
            rates[name].append(_rate(step, per_call, args.seconds, clock))
            print(f"{name}: {rates[name][-1]:,.0f} agent-steps/s", flush=True)
    results = [
        {"name": name, **meta, "agent_steps_per_s": statistics.median(rates[name]), "per_repeat": rates[name]}
        for name, meta, _ in built
    ]
    record = {
        "command": "bench/bench_batched_env.py " + " ".join(argv if argv is not None else sys.argv[1:]),
        "machine": {
            "platform": platform.platform(), "cpu_count": os.cpu_count(), "python": platform.python_version(),
            "numpy": np.__version__, "torch": torch.__version__, "torch_threads_default": torch_threads,
            "mujoco": mujoco.__version__, "load_before": load_before, "load_after": os.getloadavg(),
        },
        "clock": args.clock, "seconds_per_measure": args.seconds, "repeats": args.repeats,
        "n_agents": N_AGENTS, "results": results,
    }
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(record, indent=2) + "\n")
    table = _table(results, args.clock)
    args.md.write_text(
        "# Batched-env throughput beside VMAS and MPE\n\n"
        f"`{record['command'].strip()}`; {args.clock} time, median of {args.repeats} interleaved "
        f"measurements of {args.seconds:g} s; load average {load_before[0]:.2f} before, "
        f"{record['machine']['load_after'][0]:.2f} after; {os.cpu_count()} CPUs.\n\n" + table
    )
    print(table)
    return 0


if __name__ == "__main__":
    sys.exit(main())
