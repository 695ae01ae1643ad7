"""Where the time of one 1000-agent greedy Planner.act (old float32 path) goes: each step timed alone, then cProfile.

Run:  .venv/bin/python bench/profile_planner_call.py
"""
import cProfile, pstats, time, numpy as np, torch
torch.set_num_threads(1)
from cml.graphs import grid_world
from cml.model import CognitiveMapLearner
from cml.planner import Planner
grid = grid_world(32, 32)
m = CognitiveMapLearner(grid.n_states, grid.n_actions, 512, seed=0)
p = Planner(m, utility_table=False)
rng = np.random.default_rng(0)
nodes = rng.integers(grid.n_states, size=1000); goals = rng.integers(grid.n_states, size=1000); mask = grid.mask(nodes)
print(type(mask), mask.dtype)
for _ in range(20): p.act(nodes, goals, mask)
t=time.perf_counter(); n=200
for _ in range(n): p.act(nodes, goals, mask)
dt=(time.perf_counter()-t)/n; print("per call ms", dt*1e3, "dec/s", 1000/dt)
# line timing
def tm(f, n=300):
    f(); t=time.perf_counter()
    for _ in range(n): f()
    return (time.perf_counter()-t)/n*1e6
nt = m.node_indices(nodes)
print("node_indices us", tm(lambda: m.node_indices(nodes)))
print("goal_states us", tm(lambda: m.goal_states(goals, 1000)))
print("embed us", tm(lambda: m.embed(nt)))
gs = m.goal_states(goals,1000); s = m.embed(nt)
print("sub us", tm(lambda: gs - s))
r = gs - s
print("matmul us", tm(lambda: r @ m.W_v))
print("gate us", tm(lambda: m.gate(mask, 1000)))
u = r @ m.W_v; perm = m.gate(mask,1000)
from cml.model import winner_take_all
print("wta us", tm(lambda: winner_take_all(u, perm)))
pr = cProfile.Profile(); pr.enable()
for _ in range(200): p.act(nodes, goals, mask)
pr.disable(); pstats.Stats(pr).sort_stats("tottime").print_stats(15)
