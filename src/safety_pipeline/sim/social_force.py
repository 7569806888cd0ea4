"""Social force model of a crowd (Helbing & Molnar 1995, group terms after Moussaid et al. 2010).

Every walker a feels, scaled by its own weights (the ``*_weight`` values of
libPedestrianSFMPlugin):

- goal: ``(v0 e - v) / tau``, e the unit vector to the current waypoint;
- social (other walkers b closer than ``people_distance``): the repulsive potential
  ``exp(-(b - r_a - r_b) / sigma)`` of Helbing & Molnar's elliptical distance
  ``2b = sqrt((|r_ab| + |r_ab - v_b dt|)^2 - |v_b dt|^2)``, halved for b behind a
  (outside a's 200 degree field of view);
- obstacle (standing people: static obstacles, as static models are to the plugin):
  ``exp(-(d - r_a - r_b) / sigma_obstacle)`` away from them;
- group gaze, coherence and repulsion between walkers of one group: turn towards the group's
  centre when it is out of sight, walk towards it when farther than ``(n - 1) / 2`` m, keep
  ``GROUP_SPACING`` m from the other members;
- keeping right: a push from someone ahead comes with a sideways share (``SIDESTEP``) to a's
  right, so symmetric encounters (head on, an obstacle straight ahead) cannot deadlock.

Velocities are capped at 1.3 v0 and integrated explicitly (semi-implicit Euler). A walker
stands still until its ``start_time`` (s since the crowd's start). Waypoints count as reached
within ``goal_tolerance``; cyclic walkers then head for the next one, the others stop at their last. Pairs come from a k-d tree (people within reach) and every term is a
numpy array over pairs: one step for 100 walkers takes well under a millisecond.
"""
import numpy as np
from scipy.spatial import cKDTree

TAU = 0.5                # s, relaxation time of the goal force
SIGMA = 0.3              # m, range of the social repulsion
STEP_TIME = 2.0          # s, Helbing & Molnar's look-ahead of the other's step (v_b dt)
BEHIND = 0.5             # weight of a social force from behind
COS_VIEW = np.cos(np.radians(100.0))
SIGMA_OBSTACLE = 0.3     # m, range of the obstacle repulsion
GAZE_VIEW = np.radians(90.0)
GROUP_SPACING = 0.5      # m between the bodies of group members
MAX_SPEED_FACTOR = 1.3
SIDESTEP = 0.3           # sideways share of a push from ahead (keep right)
WEIGHT_KEYS = ("goal", "obstacle", "social", "group_gaze", "group_coh", "group_rep")


class Crowd:
    """Positions and velocities of standing and walking people, stepped by the social force model."""

    def __init__(self, specs, goal_tolerance=0.5):
        n = len(specs)
        self.names = [s.name for s in specs]
        self.position = np.array([s.position for s in specs], dtype=float).reshape(n, 2)
        self.velocity = np.zeros((n, 2))
        self.radius = np.array([s.radius for s in specs], dtype=float)
        self.yaw = np.array([s.yaw for s in specs], dtype=float)
        self.walking = np.array([s.walking for s in specs], dtype=bool)
        self.speed = np.array([s.velocity if s.walking else 0.0 for s in specs])
        self.reach = np.array([s.people_distance for s in specs], dtype=float)
        self.weights = np.array([[s.weights[k] for k in WEIGHT_KEYS] for s in specs], dtype=float).reshape(n, 6)
        self.cyclic = np.array([s.cyclic for s in specs], dtype=bool)
        self.start_time = np.array([s.start_time for s in specs], dtype=float)
        self.time = 0.0  # s since the start
        longest = max([len(s.waypoints) for s in specs] + [1])
        self.waypoints = np.zeros((n, longest, 2))
        self.waypoint_count = np.ones(n, dtype=int)
        for i, spec in enumerate(specs):
            if spec.walking:
                self.waypoints[i, :len(spec.waypoints)] = spec.waypoints
                self.waypoint_count[i] = len(spec.waypoints)
        self.target = np.zeros(n, dtype=int)
        self.arrived = ~self.walking
        self.laps = np.zeros(n, dtype=int)  # completed cycles of each walker's waypoints
        self.goal_tolerance = goal_tolerance
        labels = [s.group if s.walking else "" for s in specs]
        sizes = {label: labels.count(label) for label in set(labels) if label}
        numbers = {label: i for i, label in enumerate(sorted(sizes))}
        self.group = np.array([numbers[x] if sizes.get(x, 0) > 1 else -1 for x in labels], dtype=int)
        self._grouped = np.flatnonzero(self.group >= 0)
        self._max_reach = float(self.reach.max()) if n else 0.0
        self._movers = np.flatnonzero(self.walking)

    def goals(self):
        return self.waypoints[np.arange(len(self.names)), self.target]

    def forces(self):
        """Acceleration of every person (zero for standing people), shape (n, 2)."""
        n = len(self.names)
        accel = np.zeros((n, 2))
        movers = self._movers
        if movers.size == 0:
            return accel
        pos, vel, w = self.position, self.velocity, self.weights
        to_goal = self.goals() - pos
        e = to_goal / np.maximum(np.hypot(to_goal[:, 0], to_goal[:, 1]), 1e-9)[:, None]
        desired = np.where(self.arrived[:, None], 0.0, self.speed[:, None] * e)
        accel += w[:, 0:1] * (desired - vel) / TAU
        speed = np.hypot(vel[:, 0], vel[:, 1])[:, None]
        heading = np.where(speed > 1e-6, vel / np.maximum(speed, 1e-9), e)

        # Every (a, b) with a walking and b within a's people_distance, from a k-d tree.
        pairs = cKDTree(pos).query_pairs(self._max_reach, output_type="ndarray")
        a = np.concatenate([pairs[:, 0], pairs[:, 1]])
        b = np.concatenate([pairs[:, 1], pairs[:, 0]])
        dx, dy = pos[a, 0] - pos[b, 0], pos[a, 1] - pos[b, 1]
        d = np.maximum(np.hypot(dx, dy), 1e-9)
        keep = self.walking[a] & (d < self.reach[a])
        a, b, dx, dy, d = a[keep], b[keep], dx[keep], dy[keep], d[keep]
        ux, uy = dx / d, dy / d
        clearance = d - self.radius[a] - self.radius[b]
        fx, fy = np.zeros(a.size), np.zeros(a.size)

        # Social repulsion from walkers: gradient of exp(-b / sigma), Helbing & Molnar's ellipse.
        social = self.walking[b]
        sx, sy = vel[b, 0] * STEP_TIME, vel[b, 1] * STEP_TIME
        rx, ry = dx - sx, dy - sy
        d_step = np.maximum(np.hypot(rx, ry), 1e-9)
        reach_sum = d + d_step
        ellipse = 0.5 * np.sqrt(np.maximum(reach_sum * reach_sum - (sx * sx + sy * sy), 1e-12))
        ahead = -(heading[a, 0] * ux + heading[a, 1] * uy) >= COS_VIEW
        factor = social * w[a, 2] * np.exp(-np.maximum(ellipse - (d - clearance), 0.0) / SIGMA) \
            * np.where(ahead, 1.0, BEHIND) * reach_sum / (4.0 * ellipse * SIGMA)
        gx, gy = ux + rx / d_step, uy + ry / d_step
        fx += factor * gx
        fy += factor * gy

        # Obstacles: the standing people.
        obstacle = ~social * w[a, 1] * np.exp(-np.maximum(clearance, 0.0) / SIGMA_OBSTACLE)
        fx += obstacle * ux
        fy += obstacle * uy

        # Keeping right: a push from someone ahead comes with a share SIDESTEP of it to a's right,
        # so that symmetric encounters (head on, an obstacle straight in the way) cannot deadlock.
        side = ahead * SIDESTEP * (factor * np.hypot(gx, gy) + obstacle)
        fx -= side * uy
        fy += side * ux

        # Group repulsion: members keep GROUP_SPACING between their bodies (Moussaid et al. 2010).
        factor = (self.group[a] >= 0) & (self.group[a] == self.group[b]) & (clearance < GROUP_SPACING)
        fx += factor * w[a, 5] * ux
        fy += factor * w[a, 5] * uy
        accel[:, 0] += np.bincount(a, fx, minlength=n)
        accel[:, 1] += np.bincount(a, fy, minlength=n)

        grouped = self._grouped
        if grouped.size:
            # Gaze towards the others' centre when it is out of sight, walk to the group's centre.
            g = self.group[grouped]
            count = np.bincount(g)[g][:, None]
            total = np.stack([np.bincount(g, pos[grouped, 0]), np.bincount(g, pos[grouped, 1])], axis=1)[g]
            p = pos[grouped]
            look = (total - p) / (count - 1) - p
            cos_look = np.sum(heading[grouped] * look, axis=1) / np.maximum(np.hypot(look[:, 0], look[:, 1]), 1e-9)
            turn = np.maximum(np.arccos(np.clip(cos_look, -1.0, 1.0)) - GAZE_VIEW, 0.0)
            to_centre = total / count - p
            apart = np.maximum(np.hypot(to_centre[:, 0], to_centre[:, 1]), 1e-9)[:, None]
            cohesion = (apart > (count - 1) / 2.0) * to_centre / apart
            accel[grouped] += -w[grouped, 3:4] * turn[:, None] * vel[grouped] + w[grouped, 4:5] * cohesion
        return accel

    def step(self, dt):
        """Advance the crowd by ``dt`` seconds."""
        movers = self._movers
        if movers.size == 0:
            return
        velocity = self.velocity[movers] + self.forces()[movers] * dt
        speed = np.linalg.norm(velocity, axis=1, keepdims=True)
        limit = MAX_SPEED_FACTOR * self.speed[movers, None]
        velocity *= np.minimum(1.0, limit / np.maximum(speed, 1e-9))
        velocity[self.time < self.start_time[movers]] = 0.0   # not started yet: standing
        self.time += dt
        self.velocity[movers] = velocity
        self.position[movers] += velocity * dt
        moving = np.linalg.norm(velocity, axis=1) > 0.05
        self.yaw[movers] = np.where(moving, np.arctan2(velocity[:, 1], velocity[:, 0]), self.yaw[movers])
        self._advance_waypoints(movers)

    def redirect(self, name, goal, speed=None):
        """Send the walker ``name`` to ``goal`` (x, y) and stop it there, at ``speed`` (m/s, > 0) when
        given, else at its own; KeyError for an unknown name, ValueError for a standing person
        (standing people are obstacles, not walkers) or a speed that is not positive."""
        if name not in self.names:
            raise KeyError(f"no person named {name!r}")
        i = self.names.index(name)
        if not self.walking[i]:
            raise ValueError(f"{name!r} is a standing person, not a walker")
        if speed is not None:
            if not speed > 0:
                raise ValueError(f"speed for {name!r} must be > 0 m/s, got {speed!r}")
            self.speed[i] = speed
        self.waypoints[i, 0] = goal
        self.waypoint_count[i] = 1
        self.target[i] = 0
        self.start_time[i] = 0.0   # sent: it walks now
        self.cyclic[i] = False
        self.arrived[i] = False

    def _advance_waypoints(self, movers):
        goal = self.goals()[movers]
        reached = (np.linalg.norm(self.position[movers] - goal, axis=1) < self.goal_tolerance) & ~self.arrived[movers]
        if not reached.any():
            return
        who = movers[reached]
        last = self.target[who] + 1 >= self.waypoint_count[who]
        self.laps[who] += last & self.cyclic[who]
        self.arrived[who] = last & ~self.cyclic[who]
        self.target[who] = np.where(last, np.where(self.cyclic[who], 0, self.target[who]), self.target[who] + 1)

