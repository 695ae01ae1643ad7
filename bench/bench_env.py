"""Env throughput, shim overhead, kinematic-vs-physics speed and render fps, side by side.

Run:  MUJOCO_GL=egl .venv/bin/python bench/bench_env.py [--json PATH] [--seconds S] [--rounds K]

For N = 3, 10, 30 robots of each type and both backends, it times the parallel env stepping
random actions (agent-steps/s) and then replays the same episode on ``backend.step`` alone and
on the bare simulator: ``mujoco.mj_step(model, data, nstep=backend.substeps)`` on the env's own
compiled model (the shim's overhead is env time / bare time; env / backend.step separates the
PettingZoo layer from the backend's own bookkeeping), or, for the kinematic baseline,
``KinematicBackend.step`` plus its ray-cast lidar (MuJoCo's step includes its rangefinders). It also reports how many times faster the kinematic env is than the physics env per
agent-step, and render fps at 320×240 for both backends. Absolute figures depend on the
(shared) machine; the ratios are what to compare.

Bare MuJoCo is timed twice: as the backend steps (rangefinders computed in the last substep of
each period only; this is the reference for the shim's overhead) and as plain
``mj_step(nstep=substeps)`` with every sensor in every substep, as compiled.

Clock: by default each timing is the process's CPU time (``time.process_time``), because the
machines this runs on are shared: another process taking the core stretches wall time at random,
CPU time counts only the work done, and env and bare are then compared on the same footing
(``--clock wall`` times with ``time.perf_counter`` instead). Render fps is always wall time:
Mesa's software GL renders in threads of its own. The whole throughput suite runs ``--repeats``
times (default 3) and every figure reported is the median over the repeats; the load average is
recorded before and after.

JSON keys: ``machine`` (platform, python, mujoco, numpy, cpu count, lscpu head, load average
before and after), ``clock``, ``repeats``, ``seconds_per_measure``, ``rounds``,
``throughput`` (list of {backend, agent_type, n_agents, steps, env_agent_steps_per_s,
backend_agent_steps_per_s, bare_agent_steps_per_s, bare_all_sensors_agent_steps_per_s (NaN for
kinematic), shim_overhead (env time / bare time), env_over_backend (env time / backend.step time)}), ``kinematic_speedup`` (list of {agent_type, n_agents,
env_ratio, bare_ratio}: kinematic / mujoco agent-steps per second), ``render_fps`` (list of
{backend, agent_type, n_agents, width, height, fps}), ``per_repeat`` (the throughput list of each
repeat, unreduced).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from collections.abc import Callable

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco
import numpy as np

from nlswarm_mj.sim.env import SwarmParallelEnv

TYPES = ("holonomic", "tank", "bicycle")
SIZES = (3, 10, 30)
BACKENDS = ("mujoco", "kinematic")
RENDER_SIZE = (320, 240)
CLOCKS: dict[str, Callable[[], float]] = {"cpu": time.process_time, "wall": time.perf_counter}
_clock: Callable[[], float] = time.process_time


def _rate(fn: Callable[[], object], seconds: float, min_calls: int = 5) -> float:
    """Calls per second of ``fn``, timed for about ``seconds`` after one warm-up call."""
    fn()
    calls, start = 0, time.perf_counter()
    while True:
        fn()
        calls += 1
        elapsed = time.perf_counter() - start
        if calls >= min_calls and elapsed >= seconds:
            return calls / elapsed


def _env(backend: str, agent_type: str, n: int, render: bool = False) -> SwarmParallelEnv:
    return SwarmParallelEnv(
        agent_types=agent_type,
        n_agents=n,
        backend=backend,
        max_cycles=10**9,
        render_mode="rgb_array" if render else None,
        render_width=RENDER_SIZE[0],
        render_height=RENDER_SIZE[1],
    )


def _timed(fn: Callable[[int], None], steps: int) -> float:
    """Seconds (of the chosen clock) to run ``fn(i)`` for i = 0..steps-1."""
    start = _clock()
    for i in range(steps):
        fn(i)
    return _clock() - start


def measure_throughput(
    backend: str, agent_type: str, n: int, seconds: float, rounds: int = 3, min_steps: int = 5
) -> dict:
    """Env and bare-simulator agent-steps/s for one swarm, over the very same trajectory.

    The env runs random actions for about ``seconds``; the bare simulator replays that episode
    from the same initial state (MuJoCo: the recorded control vectors; kinematic: the same
    actions), so both meet the same contacts. Env and bare runs alternate ``rounds`` times and the
    fastest of each is kept, which filters out other processes' load on a shared machine.
    """
    env = _env(backend, agent_type, n)
    sim = env.backend
    rng = np.random.default_rng(0)
    n_actions = env.action_space(env.possible_agents[0]).n
    actions = rng.integers(n_actions, size=(64, n))
    plans = [dict(zip(env.possible_agents, row.tolist())) for row in actions]
    env.reset(seed=0)
    if backend == "mujoco":
        model = sim.model
        start_state = mujoco.MjData(model)
        mujoco.mj_copyData(start_state, model, sim.data)
        sensor_bit = int(mujoco.mjtDisableBit.mjDSBL_SENSOR)
        flags = int(model.opt.disableflags) & ~sensor_bit
    controls: list[np.ndarray] = []
    steps, start = 0, time.perf_counter()
    while steps < min_steps or time.perf_counter() - start < seconds:
        env.step(plans[steps % 64])
        if backend == "mujoco":
            controls.append(sim.data.ctrl.copy())
        steps += 1
    env_times: list[float] = []  # the recording run copies controls: it is not timed

    def env_replay() -> float:
        env.reset(seed=0)
        return _timed(lambda i: env.step(plans[i % 64]), steps)

    def backend_step(i: int) -> None:
        sim.step(actions[i % 64])
        sim.lidar()  # the kinematic lidar is cast on demand; MuJoCo's rangefinders run inside mj_step

    def backend_replay() -> float:
        env.reset(seed=0)
        return _timed(backend_step, steps)

    def bare_replay(all_sensors: bool = False) -> float:
        if backend == "kinematic":
            return backend_replay()
        data = mujoco.MjData(model)
        mujoco.mj_copyData(data, model, start_state)

        def bare_step(i: int) -> None:
            data.ctrl[:] = controls[i]
            if all_sensors:
                mujoco.mj_step(model, data, nstep=sim.substeps)
            else:  # as the backend steps: rangefinders in the last substep only
                model.opt.disableflags = flags | sensor_bit
                mujoco.mj_step(model, data, nstep=sim.substeps - 1)
                model.opt.disableflags = flags
                mujoco.mj_step(model, data)

        return _timed(bare_step, steps)

    bare_times, backend_times, every_times = [], [], []
    for _ in range(rounds):
        env_times.append(env_replay())
        bare_times.append(bare_replay())
        backend_times.append(backend_replay())
    if backend == "mujoco":
        every_times = [bare_replay(all_sensors=True) for _ in range(rounds)]
    env.close()
    env_time, bare_time, backend_time = min(env_times), min(bare_times), min(backend_times)
    return {
        "backend": backend,
        "agent_type": agent_type,
        "n_agents": n,
        "steps": steps,
        "env_agent_steps_per_s": steps * n / env_time,
        "bare_agent_steps_per_s": steps * n / bare_time,
        "backend_agent_steps_per_s": steps * n / backend_time,
        "bare_all_sensors_agent_steps_per_s": steps * n / min(every_times)
        if every_times
        else float("nan"),
        "shim_overhead": env_time / bare_time,
        "env_over_backend": env_time / backend_time,
    }


def measure_render(backend: str, agent_type: str, n: int, seconds: float) -> dict:
    """Frames per second of ``env.render()`` at RENDER_SIZE."""
    env = _env(backend, agent_type, n, render=True)
    env.reset(seed=0)
    fps = _rate(env.render, seconds)
    env.close()
    return {
        "backend": backend,
        "agent_type": agent_type,
        "n_agents": n,
        "width": RENDER_SIZE[0],
        "height": RENDER_SIZE[1],
        "fps": fps,
    }


def _machine() -> dict:
    """Where the figures came from: versions, CPU (``lscpu`` head) and load average."""
    try:
        lscpu = subprocess.run(
            ["lscpu"], check=False, capture_output=True, text=True, timeout=10
        ).stdout
    except (OSError, subprocess.SubprocessError):
        lscpu = ""
    return {
        "platform": platform.platform(),
        "processor": platform.processor() or platform.machine(),
        "cpu_count": os.cpu_count(),
        "lscpu": lscpu.splitlines()[:10],
        "python": platform.python_version(),
        "mujoco": mujoco.__version__,
        "numpy": np.__version__,
    }


def _median_rows(repeats: list[list[dict]], keys: tuple[str, ...]) -> list[dict]:
    """Row by row, each figure in ``keys`` replaced by its median over the repeats."""
    out = []
    for rows in zip(*repeats):
        row = dict(rows[0])
        for k in keys:
            row[k] = statistics.median(r[k] for r in rows)
        out.append(row)
    return out


def _speedups(throughput: list[dict]) -> list[dict]:
    """Kinematic / MuJoCo agent-steps per second for every swarm measured with both backends."""
    by_key = {(r["backend"], r["agent_type"], r["n_agents"]): r for r in throughput}
    out = []
    for (backend, agent_type, n), kin in by_key.items():
        phy = by_key.get(("mujoco", agent_type, n))
        if backend != "kinematic" or phy is None:
            continue
        out.append(
            {
                "agent_type": agent_type,
                "n_agents": n,
                "env_ratio": kin["env_agent_steps_per_s"] / phy["env_agent_steps_per_s"],
                "bare_ratio": kin["bare_agent_steps_per_s"] / phy["bare_agent_steps_per_s"],
            }
        )
    return out


def run(
    seconds: float,
    rounds: int,
    repeats: int = 3,
    types: tuple[str, ...] = TYPES,
    sizes: tuple[int, ...] = SIZES,
    render: bool = True,
) -> dict:
    """All measurements; backends interleaved per swarm so machine load hits both alike.

    The throughput suite runs ``repeats`` times; figures (and the kinematic/physics ratios,
    formed within each repeat) are medians over the repeats.
    """
    load_before = os.getloadavg()
    per_repeat: list[list[dict]] = []
    for k in range(repeats):
        throughput = []
        for agent_type in types:
            for n in sizes:
                for backend in BACKENDS:
                    throughput.append(measure_throughput(backend, agent_type, n, seconds, rounds))
                    print(
                        f"  repeat {k + 1}/{repeats}: measured {backend:9s} {agent_type:9s} N={n}",
                        file=sys.stderr,
                    )
        per_repeat.append(throughput)
    figures = (
        "env_agent_steps_per_s",
        "bare_agent_steps_per_s",
        "backend_agent_steps_per_s",
        "bare_all_sensors_agent_steps_per_s",
        "shim_overhead",
        "env_over_backend",
    )
    speedup = _median_rows([_speedups(t) for t in per_repeat], ("env_ratio", "bare_ratio"))
    fps = [measure_render(b, t, 10, seconds) for t in types for b in BACKENDS] if render else []
    return {
        "machine": {
            **_machine(),
            "load_average_before": load_before,
            "load_average_after": os.getloadavg(),
        },
        "clock": "cpu" if _clock is time.process_time else "wall",
        "repeats": repeats,
        "seconds_per_measure": seconds,
        "rounds": rounds,
        "throughput": _median_rows(per_repeat, figures),
        "kinematic_speedup": speedup,
        "render_fps": fps,
        "per_repeat": per_repeat,
    }


def print_tables(result: dict) -> None:
    """The three tables, as Markdown (pasteable into BENCHMARKS.md)."""
    m = result["machine"]
    load = lambda la: " ".join(f"{x:.2f}" for x in la)
    print(
        f"{result['clock']} clock, median of {result['repeats']} repeats; python {m['python']}, "
        f"mujoco {m['mujoco']}, numpy {m['numpy']}, {m['cpu_count']} CPUs; load average "
        f"{load(m['load_average_before'])} before, {load(m['load_average_after'])} after"
    )
    print()
    print(
        "| backend | type | N | env agent-steps/s | backend.step agent-steps/s | bare agent-steps/s "
        "| bare, all sensors every substep | env/bare time | env/backend time |"
    )
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|")
    for r in result["throughput"]:
        every = r["bare_all_sensors_agent_steps_per_s"]
        print(
            f"| {r['backend']} | {r['agent_type']} | {r['n_agents']} | {r['env_agent_steps_per_s']:,.0f} "
            f"| {r['backend_agent_steps_per_s']:,.0f} | {r['bare_agent_steps_per_s']:,.0f} "
            f"| {'—' if np.isnan(every) else f'{every:,.0f}'} | {r['shim_overhead']:.2f}× | {r['env_over_backend']:.2f}× |"
        )
    print()
    print("| type | N | kinematic/physics, env | kinematic/physics, bare |")
    print("|---|---:|---:|---:|")
    for r in result["kinematic_speedup"]:
        print(
            f"| {r['agent_type']} | {r['n_agents']} | {r['env_ratio']:.1f}× | {r['bare_ratio']:.1f}× |"
        )
    print()
    print("| backend | type | N | render fps (320×240) |")
    print("|---|---|---:|---:|")
    for r in result["render_fps"]:
        print(f"| {r['backend']} | {r['agent_type']} | {r['n_agents']} | {r['fps']:.1f} |")


def main(argv: list[str] | None = None) -> int:
    global _clock
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--json", metavar="PATH", help="also write the figures as JSON (keys: see module docstring)"
    )
    parser.add_argument(
        "--seconds", type=float, default=0.4, help="timing window per measurement (s), default 0.4"
    )
    parser.add_argument(
        "--rounds",
        type=int,
        default=3,
        help="alternating env/bare repeats within a measurement, fastest kept; default 3",
    )
    parser.add_argument(
        "--repeats",
        type=int,
        default=3,
        help="runs of the whole suite, medians reported; default 3",
    )
    parser.add_argument("--clock", choices=sorted(CLOCKS), default="cpu", help="default cpu")
    parser.add_argument(
        "--types", nargs="+", choices=TYPES, default=list(TYPES), help="agent types (default all)"
    )
    parser.add_argument(
        "--sizes", nargs="+", type=int, default=list(SIZES), help="swarm sizes (default 3 10 30)"
    )
    parser.add_argument("--no-render", action="store_true", help="skip the render fps measure")
    args = parser.parse_args(argv)
    if args.seconds <= 0 or args.rounds < 1 or args.repeats < 1 or min(args.sizes) < 1:
        parser.error(
            "--seconds must be > 0, --rounds, --repeats and --sizes >= 1; got "
            f"{args.seconds}, {args.rounds}, {args.repeats}, {args.sizes}"
        )
    _clock = CLOCKS[args.clock]
    result = run(
        args.seconds,
        args.rounds,
        args.repeats,
        tuple(args.types),
        tuple(args.sizes),
        render=not args.no_render,
    )
    print_tables(result)
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump(result, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
