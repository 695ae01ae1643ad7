"""PettingZoo's own conformance tests for nlswarm_v0, every agent type, both backends; bad input."""

import numpy as np
import pytest
from pettingzoo.test import api_test, parallel_api_test, parallel_seed_test, render_test, seed_test

import nlswarm_mj
from nlswarm_mj.agents import SPECS
from nlswarm_mj.sim.env import SwarmEnv

BACKENDS = ["kinematic", "mujoco"]
SWARMS = [("holonomic", 3), ("tank", 3), ("bicycle", 3), ("mixed", 4)]
# Physics episodes cost more: fewer cycles there, enough to cross many control periods.
CYCLES = {"kinematic": 200, "mujoco": 100}
# A mixed swarm has observations of different lengths by design; PettingZoo's tests say so.
pytestmark = [
    pytest.mark.filterwarnings("ignore:Agents have different observation space sizes"),
    pytest.mark.filterwarnings("ignore:Observations are different shapes"),
]


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("agent_types,n_agents", SWARMS)
def test_api_and_parallel_api(backend, agent_types, n_agents):
    api_test(
        nlswarm_mj.env(agent_types=agent_types, n_agents=n_agents, backend=backend),
        num_cycles=CYCLES[backend],
    )
    par = nlswarm_mj.parallel_env(agent_types=agent_types, n_agents=n_agents, backend=backend)
    parallel_api_test(par, num_cycles=CYCLES[backend])


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("agent_types,n_agents", SWARMS)
def test_seed_and_parallel_seed(backend, agent_types, n_agents):
    def aec():
        return nlswarm_mj.env(agent_types=agent_types, n_agents=n_agents, backend=backend)

    def par():
        return nlswarm_mj.parallel_env(
            agent_types=agent_types, n_agents=n_agents, backend=backend, max_cycles=10
        )

    seed_test(aec, num_cycles=10)
    parallel_seed_test(par)


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("agent_types,n_agents", SWARMS)
def test_render(backend, agent_types, n_agents):
    def make(render_mode=None):
        # render_test first builds the env in "human" mode only to read metadata; this env has
        # no window, so that probe gets a non-rendering env and every listed mode is tested.
        mode = None if render_mode == "human" else render_mode
        return nlswarm_mj.env(
            agent_types=agent_types,
            n_agents=n_agents,
            backend=backend,
            render_mode=mode,
            trails=True,
        )

    def frame_ok(frame):
        return frame.shape == (240, 320, 3) and frame.std() > 5  # a picture, not a blank

    render_test(make, custom_tests={"rgb_array": frame_ok})


@pytest.mark.parametrize("backend", BACKENDS)
def test_reset_poses_option_places_robots(backend):
    env = nlswarm_mj.parallel_env(agent_types=["holonomic", "tank"], backend=backend)
    poses = np.array([[1.0, 2.0, 0.0], [-3.0, -1.0, 1.0]])
    obs, _ = env.reset(options={"poses": poses})
    np.testing.assert_allclose(obs["agent_0"][:2], [1.0, 2.0], atol=1e-4)
    np.testing.assert_allclose(obs["agent_1"][:3], [-3.0, -1.0, 1.0], atol=1e-4)
    env.close()


@pytest.mark.parametrize("backend", BACKENDS)
def test_reward_is_minus_distance_to_target(backend):
    env = nlswarm_mj.env(agent_types="holonomic", n_agents=2, backend=backend)
    env.reset(options={"poses": [[0.0, 0.0, 0.0], [2.0, 2.0, 0.0]]})
    env.unwrapped.set_targets([[3.0, 0.0], [np.nan, np.nan]])
    for agent in env.agent_iter(2):  # one full cycle: both robots move up (+y) 0.1 m
        env.step(0)
    assert env.rewards["agent_0"] == pytest.approx(-np.hypot(3.0, 0.1), abs=0.02)
    assert env.rewards["agent_1"] == 0.0
    env.close()


@pytest.mark.parametrize("backend", BACKENDS)
def test_random_episode_stays_within_honest_bounds_without_clipping(backend):
    env = nlswarm_mj.parallel_env(agent_types="mixed", n_agents=9, backend=backend, max_cycles=150)
    obs, _ = env.reset(seed=1)
    rng = np.random.default_rng(1)
    warnings = []
    while env.agents:
        acts = {a: int(rng.integers(env.action_space(a).n)) for a in env.agents}
        obs, _, _, _, infos = env.step(acts)
        warnings += infos["agent_0"]["warnings"]
        assert all(env.observation_space(a).contains(o) for a, o in obs.items())
    assert warnings == []
    env.close()


def test_truncation_at_max_cycles_ends_the_episode():
    env = nlswarm_mj.parallel_env(agent_types="tank", n_agents=2, backend="kinematic", max_cycles=3)
    env.reset(seed=0)
    for k in range(3):
        _, _, term, trunc, _ = env.step({a: 0 for a in env.agents})
    assert all(trunc.values()) and not any(term.values()) and env.agents == []


def test_infos_have_the_documented_keys_and_mask_off_is_all_ones():
    env = nlswarm_mj.parallel_env(agent_types="tank", n_agents=1, backend="kinematic", gating=False)
    _, infos = env.reset(options={"poses": [[4.75, 0.0, 0.0]]})  # 0.05 m gap to the wall, facing it
    info = infos["agent_0"]
    assert set(info) == {"action_mask", "collisions", "warnings", "diverged"}
    assert info["action_mask"].dtype == np.int8 and info["action_mask"].all()
    assert len(info["action_mask"]) == env.action_space("agent_0").n
    _, _, _, _, infos = env.step({"agent_0": 0})
    assert infos["agent_0"]["collisions"] == 1 and infos["agent_0"]["diverged"] is False


def test_kinematic_episode_is_deterministic_under_a_seed():
    def episode(seed):
        env = nlswarm_mj.parallel_env(agent_types="mixed", n_agents=6, backend="kinematic")
        obs, _ = env.reset(seed=seed)
        rng = np.random.default_rng(7)
        trace = [np.concatenate(list(obs.values()))]
        for _ in range(30):
            obs, *_ = env.step({a: int(rng.integers(env.action_space(a).n)) for a in env.agents})
            trace.append(np.concatenate(list(obs.values())))
        return np.array(trace)

    a, b, c = episode(3), episode(3), episode(4)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)


# --- bad input ---------------------------------------------------------------------------------


def test_unknown_agent_type_is_refused():
    with pytest.raises(ValueError, match="unknown agent type 'drone'"):
        nlswarm_mj.env(agent_types="drone", backend="kinematic")


def test_n_agents_below_one_is_refused():
    with pytest.raises(ValueError, match="n_agents must be"):
        nlswarm_mj.env(n_agents=0, backend="kinematic")


def test_unknown_backend_is_refused():
    with pytest.raises(ValueError, match="unknown backend 'bullet'"):
        nlswarm_mj.env(backend="bullet")


def test_unknown_keyword_is_refused():
    with pytest.raises(ValueError, match=r"unknown argument\(s\) \['n_robots'\]"):
        nlswarm_mj.env(n_robots=3, backend="kinematic")


def test_action_outside_the_space_names_agent_and_type():
    env = nlswarm_mj.env(agent_types="holonomic", n_agents=3, backend="kinematic")
    env.reset(seed=0)
    env.step(0)
    env.step(1)
    n = len(SPECS["holonomic"].actions)
    with pytest.raises(
        ValueError, match=rf"action 7 is not in Discrete\({n}\) for agent_2 \(holonomic\)"
    ):
        env.step(7)
    par = nlswarm_mj.parallel_env(agent_types="bicycle", n_agents=2, backend="kinematic")
    par.reset(seed=0)
    n = len(SPECS["bicycle"].actions)
    with pytest.raises(
        ValueError, match=rf"action {n} is not in Discrete\({n}\) for agent_1 \(bicycle\)"
    ):
        par.step({"agent_0": 0, "agent_1": n})


def test_bad_targets_and_poses_are_refused():
    env = nlswarm_mj.parallel_env(agent_types="tank", n_agents=2, backend="kinematic")
    with pytest.raises(ValueError, match="targets must be an 2×2"):
        env.set_targets([[0.0, 0.0]])
    with pytest.raises(ValueError, match="inside the walls"):
        env.reset(options={"poses": [[9.0, 0.0, 0.0], [0.0, 0.0, 0.0]]})


def test_render_without_mode_warns_and_returns_none():
    env = SwarmEnv(backend="kinematic", n_agents=2)
    env.reset(seed=0)
    with pytest.warns(UserWarning, match="render_mode"):
        assert env.render() is None
