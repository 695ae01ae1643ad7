"""The world both simulators build: arena, swarm, control period, lidar. One dataclass."""

from __future__ import annotations

from dataclasses import dataclass, field

from nlswarm_mj.agents import BICYCLE_WHEELBASE


@dataclass(frozen=True)
class Obstacle:
    """A static box obstacle (axis-aligned), centre and half-sizes in metres."""

    x: float
    y: float
    half_x: float = 0.3
    half_y: float = 0.3


@dataclass(frozen=True)
class WorldConfig:
    """Everything a simulator backend needs to build and step the world."""

    agent_types: tuple[str, ...]
    """One agent type name per agent (see ``agents.check_agent_types``)."""
    arena_size: float = 10.0
    """Side of the square arena centred on the origin (m); walls stand at ±arena_size/2."""
    obstacles: tuple[Obstacle, ...] = ()
    """Static box obstacles."""
    control_dt: float = 0.1
    """Control period (s): one discrete action is held this long (several physics substeps)."""
    lidar_rays: int = 8
    """Rangefinder rays per agent, evenly spaced in the body frame, ray 0 along the heading (+x body)."""
    lidar_range: float = 3.0
    """Rangefinder cutoff (m); a ray that hits nothing reads this."""
    agent_radius: float = 0.2
    """Footprint radius of every robot (m)."""
    holonomic_speed: float = 1.0
    """Speed commanded by a holonomic action (m/s)."""
    tank_speed: float = 1.0
    """Forward/backward speed commanded by a tank action (m/s)."""
    tank_turn_rate: float = 2.0
    """Yaw rate commanded by a tank rotate action (rad/s)."""
    bicycle_speed: float = 1.0
    """Forward/backward speed commanded by a bicycle action (m/s)."""
    bicycle_wheelbase: float = BICYCLE_WHEELBASE
    """Distance between the bicycle's axles (m); sets the turning radius L / tan(steer)."""
    n_agents: int = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "n_agents", len(self.agent_types))
        if self.arena_size <= 4 * self.agent_radius:
            raise ValueError(f"arena_size {self.arena_size} m is too small for robots of radius {self.agent_radius} m")
        if self.control_dt <= 0:
            raise ValueError(f"control_dt must be > 0 s, got {self.control_dt}")
        if self.lidar_rays < 4:
            raise ValueError(f"lidar_rays must be >= 4, got {self.lidar_rays}")
