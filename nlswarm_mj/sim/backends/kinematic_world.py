"""The kinematic world of disc robots: contacts, ray-cast lidar and free placement, batched.

Both kinematic backends share this one implementation: the single env's swarm is positions of
shape (N, 2), the batched env's B swarms are (B, N, 2), and every function here takes any
leading batch dimensions (robots interact only within their own swarm, the last-but-one axis).
The element-wise formulas are the same whatever the batch, so a swarm inside a batch moves and
senses exactly as the single env's swarm does.

Robots are discs of ``agent_radius``. At the end of each period, overlaps with the walls (inner
faces at ±arena_size/2), box obstacles and other robots are pushed back out; a robot that was
pushed reports a collision for the period. Lidar rays start at the robot's centre, ray r at body
angle 2*pi*r/R, and are capped at ``lidar_range``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from nlswarm_mj.sim.world import WorldConfig

PLACEMENT_GAP = 0.1
"""Free space (m) kept between robots, and from walls and obstacles, by random placement."""


def _directions(
    theta: NDArray[np.float64], ray_angles: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Cosine and sine (…×R) of every ray of robots at headings ``theta`` (…)."""
    ang = theta[..., None] + ray_angles  # (…, N, R)
    c, s = np.cos(ang), np.sin(ang)
    # No exact zeros (sin 0 is 0.0): a ray parallel to a slab then reaches it at ~1e300 m, finite.
    c += 1e-300
    s += 1e-300
    return c, s


DENSE_CAST_MAX = 32
"""Up to this many robots one swarm casts every ray at every other disc in one vectorised op;
beyond, only the rays that can hit a near disc (``_disc_ranges_near``, the same ranges to the
bit). The dense cast's N²·R work made a 200-robot kinematic step 32 ms of CPU (158 µs per
robot against 26 µs at 50): BENCHMARKS.md, "Swarms of a hundred"."""


class KinematicWorld:
    """Walls, box obstacles and the disc robots of one swarm size, for any number of swarms.

    Args:
        config: the arena, obstacles, robot radius, lidar and swarm size N.
    """

    def __init__(self, config: WorldConfig) -> None:
        self.config = config
        n = config.n_agents
        self.half = config.arena_size / 2.0
        self.radius = config.agent_radius
        self.ray_angles = 2.0 * np.pi * np.arange(config.lidar_rays) / config.lidar_rays
        obs = config.obstacles
        self.box_lo = np.array([[o.x - o.half_x, o.y - o.half_y] for o in obs]).reshape(-1, 2)
        self.box_hi = np.array([[o.x + o.half_x, o.y + o.half_y] for o in obs]).reshape(-1, 2)
        self._off_diag = ~np.eye(n, dtype=bool)
        self._disc_offset = np.where(self._off_diag, -(config.agent_radius**2), np.inf)[:, :, None]
        self._order = np.sign(np.arange(n)[:, None] - np.arange(n)[None, :]).astype(np.float64)
        self._directions_cache: tuple[NDArray[np.float64], ...] | None = None

    def resolve(self, p: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
        """Push discs (…×N×2) out of walls, obstacles and each other; return new centres and who was pushed."""
        r = self.radius
        limit = self.half - r
        p0 = p
        if len(self.box_lo):
            p = p + self._box_push(p)
        if p.shape[-2] > 1:
            dx = p[..., :, 0:1] - p[..., None, :, 0]  # (…, N, N): from robot j to robot i
            dy = p[..., :, 1:2] - p[..., None, :, 1]
            d2 = dx * dx + dy * dy
            overlap = (d2 < 4.0 * r * r) & self._off_diag
            if overlap.any() and p.ndim == 2:
                p = p + self._separation(dx, dy, d2, overlap)
            elif overlap.any():
                # only the swarms with an overlap, each exactly as a swarm of its own
                n = p.shape[-2]
                flat = [a.reshape(-1, n, n) for a in (dx, dy, d2, overlap)]
                sel = np.flatnonzero(flat[3].any(axis=(1, 2)))
                p = p.reshape(-1, n, 2).copy()
                p[sel] += self._separation(*(a[sel] for a in flat))
                p = p.reshape(p0.shape)
        p = np.minimum(np.maximum(p, -limit), limit)
        pushed = (p != p0).any(axis=-1)
        return p, pushed

    def _separation(
        self,
        dx: NDArray[np.float64],
        dy: NDArray[np.float64],
        d2: NDArray[np.float64],
        overlap: NDArray[np.bool_],
    ) -> NDArray[np.float64]:
        """Displacement (k×N×2) that separates the overlapping discs of k swarms (pair offsets k×N×N)."""
        r = self.radius
        dist = np.sqrt(d2)
        apart = dist > 1e-12
        safe = np.where(apart, dist, 1.0)
        # Each robot of an overlapping pair moves half the overlap along the line of centres;
        # coincident centres split along x by index.
        depth = np.where(overlap, 0.5 * (2.0 * r - dist), 0.0)
        nx = np.where(apart, dx / safe, self._order)
        ny = np.where(apart, dy / safe, 0.0)
        return np.stack([(depth * nx).sum(axis=-1), (depth * ny).sum(axis=-1)], axis=-1)

    def _box_push(self, p: NDArray[np.float64]) -> NDArray[np.float64]:
        """Displacement (…×N×2) that moves each disc out of every box obstacle it overlaps."""
        r = self.radius
        lo, hi = self.box_lo, self.box_hi
        q = np.clip(p[..., None, :], lo, hi)
        d = p[..., None, :] - q
        dist = np.sqrt(np.einsum("...jk,...jk->...j", d, d))
        outside = dist > 1e-12
        push = np.where(
            (outside & (dist < r))[..., None],
            d / np.where(outside, dist, 1.0)[..., None] * (r - dist)[..., None],
            0.0,
        )
        inside = ~outside
        if inside.any():
            # Centre inside a box: leave through the nearest face.
            gaps = np.concatenate(
                [p[..., None, :] - lo, hi - p[..., None, :]], axis=-1
            )  # (…, N, M, 4): -x, -y, +x, +y
            face = np.argmin(gaps, axis=-1)
            amount = np.take_along_axis(gaps, face[..., None], axis=-1)[..., 0] + r
            axis = face % 2
            sign = np.where(face < 2, -1.0, 1.0)
            out = np.zeros_like(push)
            np.put_along_axis(out, axis[..., None], (sign * amount)[..., None], axis=-1)
            push = np.where(inside[..., None], out, push)
        return push.sum(axis=-2)

    def cast_rays(self, pos: NDArray[np.float64], theta: NDArray[np.float64]) -> NDArray[np.float64]:
        """Ranges (…×N×R) of all rays against walls, boxes and the swarm's other discs, capped at lidar_range."""
        cfg = self.config
        x, y = pos[..., 0:1], pos[..., 1:2]
        c, s = self._ray_directions(theta) if pos.ndim > 2 else _directions(theta, self.ray_angles)
        h = self.half
        # Walls: exit distance through the slabs |x| <= h and |y| <= h (inner faces of the walls).
        best = np.minimum((np.copysign(h, c) - x) / c, (np.copysign(h, s) - y) / s)
        np.minimum(best, cfg.lidar_range, out=best)
        if len(self.box_lo):
            ic, is_ = (1.0 / c)[..., None], (1.0 / s)[..., None]  # (…, N, R, 1) against M boxes
            tx1, tx2 = (self.box_lo[:, 0] - x[..., None]) * ic, (self.box_hi[:, 0] - x[..., None]) * ic
            ty1, ty2 = (self.box_lo[:, 1] - y[..., None]) * is_, (self.box_hi[:, 1] - y[..., None]) * is_
            t_near = np.maximum(np.minimum(tx1, tx2), np.minimum(ty1, ty2))
            t_far = np.minimum(np.maximum(tx1, tx2), np.maximum(ty1, ty2))
            hit = t_far >= np.maximum(t_near, 0.0)
            np.minimum(best, np.where(hit, np.maximum(t_near, 0.0), np.inf).min(axis=-1), out=best)
        if pos.shape[-2] > 1:
            if pos.ndim == 2 and pos.shape[0] <= DENSE_CAST_MAX:
                np.minimum(best, self._disc_ranges_dense(pos, c, s), out=best)
            else:
                self._disc_ranges_near(best, pos, theta, c, s)
        return best

    def _ray_directions(self, theta: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``_directions`` of a batch, recomputed only for the robots whose heading changed since the last call.

        Headings are often held (a holonomic robot never turns, a tank drives straight), and the
        cosines and sines are most of the cast's cost. The cache returns views: not to be written.
        """
        cached = self._directions_cache
        if cached is None or cached[0].shape != theta.shape:
            c, s = _directions(theta, self.ray_angles)
        else:
            old, c, s = cached
            turned = np.flatnonzero(old.reshape(-1) != theta.reshape(-1))  # NaN always recomputed
            if len(turned):
                c, s = c.copy(), s.copy()
                rays = len(self.ray_angles)
                fresh = _directions(theta.reshape(-1)[turned], self.ray_angles)
                c.reshape(-1, rays)[turned], s.reshape(-1, rays)[turned] = fresh
        self._directions_cache = (theta.copy(), c, s)
        return c, s

    def _disc_ranges_dense(
        self, pos: NDArray[np.float64], c: NDArray[np.float64], s: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """Range (N×R) of each ray to the nearest other disc of one swarm, every pair at once."""
        # Layout (N_j, N_i, R): the minimum over the other robots j is then one elementwise
        # minimum over contiguous N×R slabs rather than a reduction along a short last axis.
        rx = (pos[:, None, 0] - pos[None, :, 0])[..., None]  # (N, N, 1): robot i to robot j
        ry = (pos[:, None, 1] - pos[None, :, 1])[..., None]
        return self._disc_hits(c[None], s[None], rx, ry, self._disc_offset).min(axis=0)

    def _disc_ranges_near(
        self,
        best: NDArray[np.float64],
        pos: NDArray[np.float64],
        theta: NDArray[np.float64],
        c: NDArray[np.float64],
        s: NDArray[np.float64],
    ) -> None:
        """Lower ``best`` (…×N×R, in place) to each ray's range to the other discs of its swarm.

        Only the rays that can hit are cast: a disc farther than lidar_range + radius is out of
        range (``best`` is already at most lidar_range), and a ray misses a disc at distance d
        unless it points within asin(radius / d) of the disc's bearing. Both tests keep a margin
        (1 µm, 1e-7 rad) far above rounding, and the rays cast use the dense cast's formula
        element for element, so the ranges are identical to casting every ray at every disc.
        """
        n, rays = pos.shape[-2], c.shape[-1]
        flat = pos.reshape(-1, n, 2)
        rx = flat[:, None, :, 0] - flat[:, :, None, 0]  # (S, N_i, N_j): robot i to robot j
        ry = flat[:, None, :, 1] - flat[:, :, None, 1]
        d2 = rx * rx + ry * ry
        reach = self.config.lidar_range + self.radius + 1e-6
        swarm, i, j = np.nonzero((d2 < reach * reach) & self._off_diag)
        if not len(swarm):
            return
        row = swarm * n + i  # the ray-casting robot, flat
        prx, pry, pd2 = rx[swarm, i, j], ry[swarm, i, j], d2[swarm, i, j]
        # the rays (in units of the ray spacing) around the disc's bearing in the robot's body frame
        spacing = 2.0 * np.pi / rays
        centre = (np.arctan2(pry, prx) - theta.reshape(-1)[row]) / spacing
        with np.errstate(divide="ignore"):  # coincident centres: ratio inf, every ray
            ratio = self.radius / np.sqrt(pd2)
        half = np.where(ratio < 1.0, np.arcsin(np.minimum(ratio, 1.0)) + 1e-7, np.pi) / spacing
        lo = np.ceil(centre - half).astype(np.intp)
        count = np.minimum(np.floor(centre + half).astype(np.intp) - lo + 1, rays)
        pair = np.repeat(np.arange(len(row)), count)
        if not len(pair):
            return
        k = (lo[pair] + np.arange(len(pair)) - np.repeat(np.cumsum(count) - count, count)) % rays
        ray_rows = c.reshape(-1, rays), s.reshape(-1, rays)
        t = self._disc_hits(
            ray_rows[0][row[pair], k], ray_rows[1][row[pair], k], prx[pair], pry[pair], -(self.radius**2)
        )
        np.minimum.at(best.reshape(-1), row[pair] * rays + k, t)

    @staticmethod
    def _disc_hits(
        c: NDArray[np.float64],
        s: NDArray[np.float64],
        rx: NDArray[np.float64],
        ry: NDArray[np.float64],
        offset: NDArray[np.float64] | float,
    ) -> NDArray[np.float64]:
        """Range along rays (directions c, s) to discs at offsets rx, ry; inf for a miss, 0 from inside.

        ``offset`` is -radius² (+inf for a robot and itself: no self-hits).
        """
        # b: distance along the ray to its closest approach to the disc's centre
        b = c * rx + s * ry
        q = rx * rx + ry * ry + offset  # |rel|^2 - r^2
        with np.errstate(invalid="ignore"):
            t = b - np.sqrt(b * b - q)  # NaN where the ray's line misses the disc
        # Outside a disc (q >= 0) the root is at most |b|, so t < 0 exactly when the disc lies
        # behind (b < 0); a miss (NaN) fails the test too.
        t = np.where(t >= 0.0, t, np.inf)
        if (q < 0.0).any():  # inside another robot's disc (overlap): contact at range 0
            t = np.where(q < 0.0, 0.0, t)
        return t

    def random_poses(self, rng: np.random.Generator) -> NDArray[np.float64]:
        """N×3 free random poses (x, y, theta): robots apart from each other, the walls and the obstacles.

        Raises:
            ValueError: no free placement found (too many robots or obstacles for the arena).
        """
        n, r, gap = self.config.n_agents, self.radius, PLACEMENT_GAP
        limit = self.half - r - gap
        placed: list[NDArray[np.float64]] = []
        for i in range(n):
            for _ in range(2000):
                xy = rng.uniform(-limit, limit, size=2)
                if placed and (np.linalg.norm(np.asarray(placed) - xy, axis=1) < 2 * r + gap).any():
                    continue
                if len(self.box_lo):
                    q = np.clip(xy, self.box_lo, self.box_hi)
                    if (np.linalg.norm(q - xy, axis=1) < r + gap).any():
                        continue
                placed.append(xy)
                break
            else:
                raise ValueError(
                    f"could not place robot {i} of {n} (radius {r} m) freely in a {self.config.arena_size} m "
                    f"arena with {len(self.box_lo)} obstacles; use fewer robots or a larger arena"
                )
        theta = rng.uniform(-np.pi, np.pi, size=n)
        return np.column_stack([np.asarray(placed), theta])
