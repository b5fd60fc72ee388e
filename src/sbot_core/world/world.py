"""The simulated world without ROS: pybullet bodies and contacts, analytic sensors.

One World owns one pybullet physics server in DIRECT mode (its own physicsClientId), so several
Worlds in one process, or in one thread after another, never share state.

Physics model (docs/design.md#world):
- s-bots are cylinders (r_sbot, sbot_height, sbot_mass); nest and prey are static cylinders
  (mass 0). There is no gravity and no ground: the world is planar and the wheels are kinematic.
- At each control step every robot's base velocity is set from differential-drive kinematics,
  v = (left + right) / 2, omega = (right - left) / axle_length, the linear velocity pointing
  along the chord of the step's arc (length v * t_control * sinc), so a free robot lands exactly
  on its arc. One pybullet step of t_control then runs physics_substeps substeps in which the
  contacts (frictionless, inelastic) are resolved. Afterwards a robot that a contact lifted or
  tilted is put back onto the plane: z = sbot_height / 2, roll = pitch = 0.
- Rim contacts of upright cylinders would tip them over, and the projection would then undo
  the contact's push (bodies sink into each other): roll and pitch therefore get a huge inertia,
  so contact impulses only translate a robot and turn it about z.
- Wheel commands are clipped to [-v_max, v_max] per wheel; non-finite commands are refused.
- Determinism: a World is a pure function of (params, robot_count, seed, prey_distance) and the
  sequence of calls made on it; the same calls give bit-identical poses and readings.

Sensors are computed analytically from the poses (camera.py, proximity.py). Their noise is drawn
from the trial's sensor-noise stream (seeding.py), camera before proximity, once per step:
sense() returns the cached readings when nothing changed since its last call.
"""

from itertools import chain
import math
from typing import Sequence

import numpy as np
import pybullet as p

from sbot_core.world import camera, proximity
from sbot_core import colours as col
from sbot_core.world.params import WorldParams
from sbot_core.world.placement import initial_placement
from sbot_core.controller.readings import (
    CAMERA_ANGLE_INCREMENT, CameraReading, ProximityReading, WheelCommand)
from sbot_core.seeding import sensor_noise_rng

NEST_XY = (0.0, 0.0)  # [m] the nest sits at the origin (docs/design.md#geometry)
ROLL_PITCH_INERTIA = 1e3  # [kg m^2] about x and y: keeps the cylinders upright in contacts
#: The LED colours a robot can show (set_led), as a set for the whole swarm's check at once.
_ROBOT_COLOURS = frozenset(col.ROBOT_COLOURS)


class World:
    """Robots, nest and optional prey; advanced one control step at a time."""

    # Set by reset (the first time from __init__).
    seed: int
    robot_count: int
    prey_distance: float
    _angle_increment: float     # [rad]
    #: The readings of the world's version they were taken at (sense), None when outdated.
    _sensed: tuple[int, list[tuple[CameraReading, ProximityReading]]] | None

    def __init__(self, params: WorldParams = WorldParams(), robot_count: int = 10,
                 seed: int = 0, prey_distance: float = 0.0) -> None:
        if params.d_camera < params.r_sbot + params.proximity.range:
            raise ValueError('d_camera must reach r_sbot + proximity.range: the proximity '
                             'sensors are read off the exact camera rays')
        self.params = params
        self._client = -1
        self._client = p.connect(p.DIRECT)
        if self._client < 0:
            raise RuntimeError('could not start a pybullet DIRECT physics server')
        try:
            self.reset(seed, robot_count, prey_distance)
        except Exception:
            self.close()
            raise

    # Life cycle -------------------------------------------------------------------------------

    def reset(self, seed: int | None = None, robot_count: int | None = None,
              prey_distance: float | None = None) -> None:
        """Start a new trial; an argument left out keeps its previous value."""
        seed = self.seed if seed is None else seed
        robot_count = self.robot_count if robot_count is None else int(robot_count)
        prey_distance = self.prey_distance if prey_distance is None else float(prey_distance)
        # Placement first: if it fails, the World is left as it was.
        placement = initial_placement(self.params, robot_count, seed, prey_distance)
        self.seed, self.robot_count, self.prey_distance = int(seed), robot_count, prey_distance
        self._build(placement.poses, placement.prey)
        self._noise_rng = sensor_noise_rng(self.seed)

    def close(self) -> None:
        """Disconnect the physics server; the World cannot be used afterwards."""
        if self._client >= 0:
            try:
                p.disconnect(physicsClientId=self._client)
            except p.error:
                pass
            self._client = -1

    def __enter__(self) -> 'World':
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self) -> None:
        try:
            self.close()
        except Exception:
            pass

    # State ------------------------------------------------------------------------------------

    @property
    def step_index(self) -> int:
        return self._step_index

    @property
    def time(self) -> float:
        """Simulated time [s] since the trial's start."""
        return self._step_index * self.params.t_control

    @property
    def stamp_ns(self) -> int:
        """Simulated time [ns] of the current step, exact: step_index * t_control."""
        return self._step_index * self._t_control_ns

    @property
    def nest(self) -> tuple[float, float]:
        return NEST_XY

    @property
    def prey(self) -> tuple[float, float] | None:
        return self._prey

    @property
    def static_xyr(self) -> np.ndarray:
        """x [m], y [m], radius [m] of the static bodies: the nest, then the prey if any."""
        return self._static_xyr.copy()

    @property
    def static_colours(self) -> np.ndarray:
        """Camera colours of the static bodies (NEST, PREY), uint8, in static_xyr's order."""
        return self._static_colours.copy()

    @property
    def colours(self) -> np.ndarray:
        """LED colour of each robot, uint8 (N,) (a copy)."""
        return self._colours.copy()

    def poses(self) -> np.ndarray:
        """x [m], y [m], yaw [rad] in [-pi, pi] of each robot, float64 (N, 3) (a copy)."""
        return self._poses.copy()

    def wheel_speeds(self) -> np.ndarray:
        """Clipped (left, right) wheel speeds [m/s] in force, float64 (N, 2) (a copy)."""
        return self._wheels.copy()

    # Commands ---------------------------------------------------------------------------------

    def set_wheel_speeds(self, i: int, command: WheelCommand) -> None:
        """Wheel speeds for robot i from now on; each wheel clipped to [-v_max, v_max]."""
        self._wheels[self._index(i)] = self._clipped(i, command)

    def set_all(self, commands: Sequence[WheelCommand]) -> None:
        """Wheel speeds of every robot, in robot order (set_wheel_speeds for each, at once:
        np.maximum then np.minimum are its min(max(v, -v_max), v_max) per wheel)."""
        if len(commands) != self.robot_count:
            raise ValueError(f'{len(commands)} commands for {self.robot_count} robots')
        # WheelCommands are (left, right) tuples: one flat list of floats is the quickest way
        # into numpy. Its sum is finite when every value is, unless it overflows (then the
        # command by command check decides).
        speeds = list(chain.from_iterable(commands))
        if not math.isfinite(sum(speeds)):
            for i, command in enumerate(commands):
                self._clipped(i, command)       # raises for the first non-finite command
        v_max = self.params.v_max
        out = self._wheels
        wheels = np.array(speeds, dtype=np.float64).reshape(out.shape)
        np.minimum(np.maximum(wheels, -v_max, out=out), v_max, out=out)

    def _clipped(self, i: int, command: WheelCommand) -> tuple[float, float]:
        left, right = float(command.left), float(command.right)
        if not (math.isfinite(left) and math.isfinite(right)):
            raise ValueError(f'robot {i}: wheel speeds must be finite, not ({left}, {right})')
        v_max = self.params.v_max
        return min(max(left, -v_max), v_max), min(max(right, -v_max), v_max)

    def set_led(self, i: int, colour: int) -> None:
        """LED colour of robot i: BLUE, GREEN, RED or WHITE (what a robot can show)."""
        self._check_led(i, colour)
        i = self._index(i)
        if self._colours[i] != colour:
            self._colours[i] = colour
            self._version += 1

    def set_leds(self, colours: Sequence[int]) -> None:
        """LED colours of every robot, in robot order (set_led for each, at once)."""
        if len(colours) != self.robot_count:
            raise ValueError(f'{len(colours)} colours for {self.robot_count} robots')
        if not _ROBOT_COLOURS.issuperset(colours):
            for i, colour in enumerate(colours):
                self._check_led(i, colour)      # raises for the first colour not allowed
        new = np.array(colours, dtype=np.uint8)
        if new.tobytes() != self._colours.tobytes():
            self._colours[:] = new
            self._version += 1

    @staticmethod
    def _check_led(i: int, colour: int) -> None:
        if colour not in col.ROBOT_COLOURS:
            raise ValueError(f'robot {i}: a robot shows one of {col.ROBOT_COLOURS}, '
                             f'not {colour}')

    def set_pose(self, i: int, x: float, y: float, yaw: float) -> None:
        """Move robot i (tests, set-ups by hand); overlaps are resolved by the next step."""
        i = self._index(i)
        yaw = math.atan2(math.sin(yaw), math.cos(yaw))
        p.resetBasePositionAndOrientation(self._robot_ids[i], (x, y, self._z),
                                          (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)),
                                          physicsClientId=self._client)
        self._poses[i] = (x, y, yaw)
        self._version += 1

    # Stepping and sensing ---------------------------------------------------------------------

    def step(self) -> None:
        """Advance by t_control with the wheel speeds in force; then step_index += 1.

        Velocities are set once per control step (see the module docstring); pybullet
        subdivides the step into physics_substeps substeps for the contacts.
        """
        params = self.params
        client = self._client
        z = self._z
        poses = self._poses
        v = 0.5 * (self._wheels[:, 0] + self._wheels[:, 1])
        omega = (self._wheels[:, 1] - self._wheels[:, 0]) / params.axle_length
        turn = 0.5 * omega * params.t_control
        # Chord of the arc travelled in t_control, as a speed: v sin(turn) / turn along
        # yaw + turn; with omega constant over the step a free robot lands exactly on its arc.
        chord = v * np.sinc(turn / math.pi)
        heading = poses[:, 2] + turn
        vx = (chord * np.cos(heading)).tolist()
        vy = (chord * np.sin(heading)).tolist()
        omega = omega.tolist()
        reset_velocity = p.resetBaseVelocity
        for i, body in enumerate(self._robot_ids):
            reset_velocity(body, (vx[i], vy[i], 0.0), (0.0, 0.0, omega[i]),
                           physicsClientId=client)
        p.stepSimulation(physicsClientId=client)
        get_pose = p.getBasePositionAndOrientation
        rows = []
        for body in self._robot_ids:
            (x, y, bz), (qx, qy, qz, qw) = get_pose(body, physicsClientId=client)
            yaw = math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
            if bz != z or qx != 0.0 or qy != 0.0:
                # A contact lifted or tilted it: back onto the plane, upright.
                p.resetBasePositionAndOrientation(
                    body, (x, y, z), (0.0, 0.0, math.sin(0.5 * yaw), math.cos(0.5 * yaw)),
                    physicsClientId=client)
            rows.append((x, y, yaw))
        if rows:
            poses[:] = rows
        self._step_index += 1
        self._version += 1

    def sense(self) -> list[tuple[CameraReading, ProximityReading]]:
        """Camera and proximity readings of every robot for the current state, in robot order.

        They carry step = step_index and stamp_ns = step_index * t_control [ns]; their arrays are
        rows of one batch per call, float32 / uint8 as in the messages.
        """
        if self._sensed is not None and self._sensed[0] == self._version:
            return self._sensed[1]
        params = self.params
        ranges, seen = camera.cast_all(
            self._poses, self._colours, r_sbot=params.r_sbot, static_xyr=self._static_xyr,
            static_colours=self._static_colours, d_camera=params.d_camera,
            n_bearings=params.camera_bearings)
        # Proximity from the exact rays, before the camera's own noise is added to them.
        exact_activations = proximity.activations_from_ranges(ranges, r_sbot=params.r_sbot,
                                                              model=params.proximity)
        camera.add_noise(ranges, seen, params.camera_noise, self._noise_rng, params.d_camera)
        activations = proximity.add_noise(exact_activations, params.proximity, self._noise_rng)
        ranges = ranges.astype(np.float32)
        step, stamp = self._step_index, self.stamp_ns
        angles = proximity.sensor_angles(params.proximity.count)
        readings = list(zip(
            CameraReading.rows(ranges, seen, angle_min=0.0, angle_increment=self._angle_increment,
                               range_max=params.d_camera, step=step, stamp_ns=stamp),
            ProximityReading.rows(angles, activations, step=step, stamp_ns=stamp)))
        self._sensed = (self._version, readings)
        return readings

    # Internals --------------------------------------------------------------------------------

    def _index(self, i: int) -> int:
        if not 0 <= i < self.robot_count:
            raise IndexError(f'robot index {i} out of range for {self.robot_count} robots')
        return int(i)

    def _build(self, poses: np.ndarray, prey: tuple[float, float] | None) -> None:
        """A fresh physics world with the given robots and static bodies."""
        params = self.params
        client = self._client
        p.resetSimulation(physicsClientId=client)
        p.setGravity(0.0, 0.0, 0.0, physicsClientId=client)
        p.setPhysicsEngineParameter(
            fixedTimeStep=params.t_control, numSubSteps=params.physics_substeps,
            deterministicOverlappingPairs=1, physicsClientId=client)
        self._z = 0.5 * params.sbot_height
        robot_shape = p.createCollisionShape(p.GEOM_CYLINDER, radius=params.r_sbot,
                                             height=params.sbot_height, physicsClientId=client)
        self._robot_ids = []
        for x, y, yaw in poses:
            body = p.createMultiBody(
                baseMass=params.sbot_mass, baseCollisionShapeIndex=robot_shape,
                basePosition=(x, y, self._z),
                baseOrientation=(0.0, 0.0, math.sin(0.5 * yaw), math.cos(0.5 * yaw)),
                useMaximalCoordinates=False, physicsClientId=client)
            self._robot_ids.append(body)
        statics = [(NEST_XY[0], NEST_XY[1], params.r_nest, col.NEST)]
        if prey is not None:
            statics.append((prey[0], prey[1], params.r_prey, col.PREY))
        self._static_ids = []
        for x, y, radius, _ in statics:
            shape = p.createCollisionShape(p.GEOM_CYLINDER, radius=radius,
                                           height=params.sbot_height, physicsClientId=client)
            self._static_ids.append(p.createMultiBody(
                baseMass=0.0, baseCollisionShapeIndex=shape, basePosition=(x, y, self._z),
                useMaximalCoordinates=False, physicsClientId=client))
        for body in self._robot_ids + self._static_ids:
            p.changeDynamics(body, -1, lateralFriction=0.0, spinningFriction=0.0,
                             rollingFriction=0.0, restitution=0.0, linearDamping=0.0,
                             angularDamping=0.0,
                             activationState=p.ACTIVATION_STATE_DISABLE_SLEEPING,
                             physicsClientId=client)
        upright = ROLL_PITCH_INERTIA   # see the module docstring
        spin = 0.5 * params.sbot_mass * params.r_sbot ** 2   # [kg m^2] solid cylinder about z
        for body in self._robot_ids:
            p.changeDynamics(body, -1, localInertiaDiagonal=(upright, upright, spin),
                             physicsClientId=client)
        self._static_xyr = np.array([s[:3] for s in statics], dtype=np.float64)
        self._static_colours = np.array([s[3] for s in statics], dtype=np.uint8)
        self._prey = prey
        n = len(poses)
        self._poses = np.array(poses, dtype=np.float64).reshape(n, 3)
        self._colours = np.full(n, col.WHITE, dtype=np.uint8)  # all start as explorers
        self._wheels = np.zeros((n, 2))
        self._step_index = 0
        self._t_control_ns = round(params.t_control * 1e9)
        self._version = 0
        self._sensed = None
        if params.camera_bearings == 360:
            self._angle_increment = float(CAMERA_ANGLE_INCREMENT)
        else:
            self._angle_increment = float(np.float32(2.0 * math.pi / params.camera_bearings))
