"""The simulated world: a scenario's crowd on sim time, and the stereo pair seen from a vehicle pose."""
from dataclasses import dataclass

import numpy as np

from safety_pipeline.sim.camera import StereoCamera, optical_pose
from safety_pipeline.sim.renderer import StereoRenderer
from safety_pipeline.sim.social_force import Crowd


@dataclass(frozen=True)
class PersonState:
    id: int
    name: str
    position: tuple   # (x, y) m, feet on the ground
    velocity: tuple   # (vx, vy) m/s
    radius: float
    walking: bool


class World:
    """A :class:`Scenario` stepped in fixed sim-time steps; renders from any vehicle pose."""

    def __init__(self, scenario, camera=StereoCamera(), mount_xyz=(0.0, 0.0, 0.0), step=0.05):
        self.scenario = scenario
        self.crowd = Crowd(scenario.people)
        self.renderer = StereoRenderer(camera, scenario.ground_seed)
        self.mount_xyz = tuple(mount_xyz)
        self.step_size = step
        self.steps = 0
        self.ids = np.arange(len(scenario.people))

    @property
    def time(self):
        """Sim time in seconds since the start (exact multiples of the step)."""
        return self.steps * self.step_size

    def step(self):
        self.crowd.step(self.step_size)
        self.steps += 1

    def people(self):
        crowd = self.crowd
        return [PersonState(int(i), crowd.names[i], tuple(crowd.position[i]), tuple(crowd.velocity[i]),
                            float(crowd.radius[i]), bool(crowd.walking[i])) for i in self.ids]

    def render(self, T_map_base):
        """``(left, right)`` images of the camera on a vehicle at ``T_map_base`` (4x4)."""
        crowd = self.crowd
        return self.renderer.render(optical_pose(T_map_base, self.mount_xyz), crowd.position, crowd.yaw, self.ids)
