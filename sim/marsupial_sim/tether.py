"""The tether and the UAV it holds: one PyBullet multibody, rooted at the reel on the UGV.

Model
    * Base: the spool (its origin at the reel's tether exit), welded to the UGV with a fixed
      constraint. It weighs ``spool_mass_kg`` (1 kg by default): the weld is solved iteratively
      and a feather-light base would let the chain drag it off.
    * ``N`` rigid capsule segments joined by spherical joints, ``N = round(L / segment_length_m)``
      (clamped to ``min_segments`` .. 29), each of length ``ds = L / N``. A segment's mass
      ``rho * ds`` sits at its far node (a lumped-mass chain: node masses ``rho * ds``). Reduced
      coordinates (Featherstone) keep every segment exactly its length: the chain cannot stretch.
      Lumped masses, not uniform rods, and ``ds`` not much below 0.25 m, because the chain is
      integrated explicitly: its fastest (zig-zag) mode has ``omega ~ 2 sqrt(T / rho) / ds``,
      which must stay below ``2 / dt`` at the tensions the UAV can pull. Rods (small rotational
      inertia) and short segments made a taut tether blow up at 240 Hz.
    * The UAV: the last link, hanging on a spherical joint at its tether attachment point (a
      free pivot, no torque through the tether), with the mass, inertia and collision box of
      ``models/quadrotor.urdf``. Rotor forces are applied to this link.

    Putting the UAV inside the articulated body, instead of tying a separate body to the chain
    end with a point-to-point constraint, matters: PyBullet's iterative solver cannot hold a
    0.6 kg body on a 0.4 g chain link (a taut tether pulled apart or produced NaNs in tests).

    The chain collides with the static world (ground, walls, boxes), not with itself, the UAV or
    (unless ``collide_with_ugv``) the UGV. The UAV collides with everything but the tether. With
    several teams (``collide_teams``) a chain also collides with the other teams' chains and UAVs.
    Filtering is by collision group and mask, set consistently on both sides of every pair
    (PyBullet let a pair collide when only one side's mask admitted the other's group).

Variable length
    PyBullet cannot change a multibody's link lengths in place, so when the reel's paid-out length
    has moved by ``rebuild_step_m`` (1 mm) from the built length (the winch moves at
    ``ReelConfig.update_hz``, 20 Hz, see :mod:`marsupial_sim.team`), the multibody is rebuilt with
    the new segment length, the same joint velocities, and joint angles turned slightly so that
    the UAV end stays where it is (a few FABRIK inverse-kinematics passes between the fixed reel
    exit and the old end point). Paying out adds sag without pushing the UAV; reeling in a slack
    tether takes sag out; reeling in a taut tether cannot keep the end, so it pulls the UAV
    toward the reel, as a winch does. When the segment
    count changes (every ``segment_length_m`` of pay-out) the shape is resampled onto the new
    count. Joint velocities are recomputed so every link keeps its world angular velocity.
    Between rebuilds the length is exact.
"""

from __future__ import annotations

import logging
import math

import numpy as np

from marsupial_sim.config import MAX_TETHER_SEGMENTS, TetherConfig
from marsupial_sim.geometry import quat_between, quat_conjugate, quat_multiply, quat_to_matrix
from marsupial_sim.uav_model import UavBody

_LOG = logging.getLogger(__name__)

#: Collision groups (bit masks) the sim uses.
GROUP_DYNAMIC = 1
#: PyBullet's group for static (mass 0) bodies; the sim sets it on ground and obstacles.
GROUP_STATIC = 2
GROUP_TETHER = 4
GROUP_UGV = 8
GROUP_UAV = 16


#: A chain whose chord is within this fraction of its length counts as taut when it is rebuilt.
TAUT_SLACK = 0.02


def fabrik(points: np.ndarray, root: np.ndarray, goal: np.ndarray, ds: float, iterations: int = 4) -> np.ndarray:
    """FABRIK inverse kinematics: move the polyline ``points`` (N+1, 3) [m] as little as it
    takes to have segments of length ``ds`` [m] from ``root`` toward ``goal``. An unreachable goal
    leaves the chain stretched toward it, short of it.

    Plain Python floats, node by node (the passes are sequential): the same arithmetic as a
    numpy version, bit for bit, at a sixth of its cost on 20-node chains (it runs at every
    chain rebuild)."""
    ref = [tuple(float(v) for v in p) for p in np.asarray(points, dtype=float)]
    nodes = [list(p) for p in ref]
    n = len(nodes) - 1
    sqrt = math.sqrt

    def unit(vx, vy, vz, fx, fy, fz):
        norm = sqrt(vx * vx + vy * vy + vz * vz)
        if norm > 1e-12:
            return vx / norm, vy / norm, vz / norm
        fb = sqrt(fx * fx + fy * fy + fz * fz)
        if fb > 1e-12:
            return fx / fb, fy / fb, fz / fb
        return 0.0, 0.0, 1.0

    gx, gy, gz = (float(v) for v in goal)
    rx, ry, rz = (float(v) for v in root)
    for _ in range(iterations):
        nodes[-1] = [gx, gy, gz]
        for k in range(n - 1, -1, -1):
            a, b, ra, rb = nodes[k], nodes[k + 1], ref[k], ref[k + 1]
            ux, uy, uz = unit(a[0] - b[0], a[1] - b[1], a[2] - b[2], ra[0] - rb[0], ra[1] - rb[1], ra[2] - rb[2])
            nodes[k] = [b[0] + ds * ux, b[1] + ds * uy, b[2] + ds * uz]
        nodes[0] = [rx, ry, rz]
        for k in range(n):
            a, b, ra, rb = nodes[k], nodes[k + 1], ref[k], ref[k + 1]
            ux, uy, uz = unit(b[0] - a[0], b[1] - a[1], b[2] - a[2], rb[0] - ra[0], rb[1] - ra[1], rb[2] - ra[2])
            nodes[k + 1] = [a[0] + ds * ux, a[1] + ds * uy, a[2] + ds * uz]
    return np.array(nodes)


def quats_between(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Shortest rotations (N, 4) (xyzw) taking the directions ``u`` (N, 3) onto ``v`` (N, 3), all
    at once (as :func:`~marsupial_core.transforms.quat_between` does one; a nearly opposite pair
    is handed to it)."""
    u = u / np.linalg.norm(u, axis=1, keepdims=True)
    v = v / np.linalg.norm(v, axis=1, keepdims=True)
    c = np.einsum("ij,ij->i", u, v)
    q = np.column_stack([np.cross(u, v), 1.0 + c])
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    for i in np.nonzero(c < -1.0 + 1e-12)[0]:
        q[i] = quat_between(u[i], v[i])
    return q


def direct_call(client, name: str):
    """``client.<name>`` bound once: for a ``BulletClient`` the pybullet function with its
    ``physicsClientId`` (what the client's ``__getattr__`` builds on every call), else the
    attribute itself. For the calls made every physics step."""
    import functools

    import pybullet

    cid = getattr(client, "_client", None)
    if isinstance(cid, int):
        return functools.partial(getattr(pybullet, name), physicsClientId=cid)
    return getattr(client, name)


class TetherChain:
    """Builds, rebuilds and reads the tether + UAV multibody.

    Args:
        client: the BulletClient.
        config: tether settings.
        ugv_body: UGV body id.
        ugv_parent_frame: (pos, orn) of the reel frame in the UGV base's inertial (centre of
            mass) frame, as ``createConstraint`` wants it.
        uav: the UAV's rigid-body figures; uav_mass_kg overrides its mass (inertia scaled).
        attach_body_m: tether attachment point in the UAV body frame [m].
        spool_mass_kg: base body mass [kg].
        gui: create visual shapes (only useful with a GUI connection).
        collide_teams: several teams share the world: the segments also collide with other
            tethers and UAVs, and the UAV with other tethers (never with its own chain: a
            multibody's links do not collide with each other, PyBullet's self-collision is off).
    """

    def __init__(self, client, config: TetherConfig, ugv_body: int, ugv_parent_frame, uav: UavBody,
                 uav_mass_kg: float, attach_body_m, spool_mass_kg: float = 1.0, gui: bool = False,
                 collide_teams: bool = False):
        import pybullet

        self._pb = pybullet
        self._p = client
        self.cfg = config
        self._ugv = ugv_body
        self._ugv_frame = ugv_parent_frame
        self._attach = np.asarray(attach_body_m, float)
        self._gui = gui
        self._collide_teams = collide_teams
        self._get_link_state = direct_call(client, "getLinkState")
        self._get_joint_multidof = direct_call(client, "getJointStateMultiDof")
        self._apply_force = direct_call(client, "applyExternalForce")
        self._apply_torque = direct_call(client, "applyExternalTorque")
        self._spool_mass = float(spool_mass_kg)
        self.uav_mass = float(uav_mass_kg)
        scale = self.uav_mass / uav.mass_kg
        self.uav_inertia = tuple(float(v) * scale for v in uav.inertia_diag)
        self._uav_box_half = [0.5 * v for v in uav.collision_box_m]
        self._shape_cache: dict[int, tuple[int, int]] = {}
        self._uav_shapes: tuple[int, int] | None = None
        self.body: int | None = None
        self._reel_cid: int | None = None
        self._pin: tuple[list, list] | None = None
        self._pin_cid: int | None = None
        self.segment_length = 0.0
        self.rebuilds = 0
        self.n = 0

    def segments_for(self, length: float) -> int:
        """Segment count for a paid-out length [m]."""
        c = self.cfg
        return int(min(MAX_TETHER_SEGMENTS, max(c.min_segments, round(length / c.segment_length_m))))

    @property
    def uav_link(self) -> int:
        """Link index of the UAV in :attr:`body`."""
        return self.n

    # ---------------------------------------------------------------- build
    def _segment_shapes(self, ds: float) -> tuple[int, int]:
        key = int(round(ds * 1000.0))  # collision geometry cached per millimetre
        if key not in self._shape_cache:
            pb, p = self._pb, self._p
            r = 0.5 * self.cfg.diameter_m
            h = max(key / 1000.0, 1e-3)
            col = p.createCollisionShape(pb.GEOM_CAPSULE, radius=r, height=h,
                                         collisionFramePosition=[0, 0, 0.5 * h])
            vis = -1
            if self._gui:
                vis = p.createVisualShape(pb.GEOM_CAPSULE, radius=max(r, 0.006), length=h,
                                          visualFramePosition=[0, 0, 0.5 * h], rgbaColor=[0.95, 0.55, 0.1, 1])
            self._shape_cache[key] = (col, vis)
        return self._shape_cache[key]

    def _uav_shape(self) -> tuple[int, int]:
        if self._uav_shapes is None:
            pb, p = self._pb, self._p
            com = (-self._attach).tolist()
            col = p.createCollisionShape(pb.GEOM_BOX, halfExtents=self._uav_box_half, collisionFramePosition=com)
            vis = -1
            if self._gui:
                vis = p.createVisualShape(pb.GEOM_BOX, halfExtents=[self._uav_box_half[0], self._uav_box_half[1], 0.02],
                                          visualFramePosition=com, rgbaColor=[0.15, 0.15, 0.25, 1])
            self._uav_shapes = (col, vis)
        return self._uav_shapes

    def _create(self, n: int, ds: float, base_pos, base_orn, joint_q, joint_w, base_vel=None) -> None:
        """(Re)create the multibody with ``n`` segments of length ``ds`` [m] and the given joint
        states (``n + 1`` quaternions and angular velocities, the last for the UAV)."""
        p, pb = self._p, self._pb
        self._remove()
        col, vis = self._segment_shapes(ds)
        ucol, uvis = self._uav_shape()
        m = self.cfg.linear_density_kg_m * ds
        nl = n + 1
        self.body = body = p.createMultiBody(
            baseMass=self._spool_mass, baseCollisionShapeIndex=-1, baseVisualShapeIndex=-1,
            basePosition=list(base_pos), baseOrientation=list(base_orn),
            linkMasses=[m] * n + [self.uav_mass],
            linkCollisionShapeIndices=[col] * n + [ucol], linkVisualShapeIndices=[vis] * n + [uvis],
            linkPositions=[[0, 0, 0]] + [[0, 0, ds]] * n, linkOrientations=[[0, 0, 0, 1]] * nl,
            linkInertialFramePositions=[[0, 0, ds]] * n + [(-self._attach).tolist()],
            linkInertialFrameOrientations=[[0, 0, 0, 1]] * nl,
            linkParentIndices=list(range(nl)), linkJointTypes=[pb.JOINT_SPHERICAL] * nl,
            linkJointAxis=[[0, 0, 1]] * nl)
        # a small isotropic inertia at each node mass (a point mass has none; zero would make
        # the spherical joints singular); it does not change the static shape
        inertia = max(m * ds * ds / 12.0, 1e-10)
        p.changeDynamics(body, -1, localInertiaDiagonal=[0.002 * self._spool_mass] * 3,
                         linearDamping=self.cfg.drag_per_s, angularDamping=self.cfg.drag_per_s)
        mask = GROUP_STATIC | (GROUP_UGV if self.cfg.collide_with_ugv else 0)
        uav_mask = 0xFFFF ^ GROUP_TETHER
        if self._collide_teams:
            mask |= GROUP_TETHER | GROUP_UAV
            uav_mask = 0xFFFF
        p.setCollisionFilterGroupMask(body, -1, 0, 0)
        for j in range(n):
            p.changeDynamics(body, j, localInertiaDiagonal=[inertia] * 3,
                             lateralFriction=self.cfg.lateral_friction)
            p.setCollisionFilterGroupMask(body, j, GROUP_TETHER, mask)
        p.changeDynamics(body, n, localInertiaDiagonal=list(self.uav_inertia))
        p.setCollisionFilterGroupMask(body, n, GROUP_UAV, uav_mask)
        joints = list(range(nl))
        p.resetJointStatesMultiDof(body, joints, targetValues=[list(q) for q in joint_q],
                                   targetVelocities=[list(w) for w in joint_w])
        # spherical joints start with a default motor; zero gains and force make them free pivots
        p.setJointMotorControlMultiDofArray(body, joints, pb.POSITION_CONTROL,
                                            targetPositions=[[0, 0, 0, 1]] * nl, positionGains=[0.0] * nl,
                                            velocityGains=[0.0] * nl, forces=[[0.0, 0.0, 0.0]] * nl)
        if base_vel is not None:
            p.resetBaseVelocity(body, list(base_vel[0]), list(base_vel[1]))
        p.enableJointForceTorqueSensor(body, 0, True)
        p.enableJointForceTorqueSensor(body, n, True)
        fpos, forn = self._ugv_frame
        self._reel_cid = p.createConstraint(self._ugv, -1, body, -1, pb.JOINT_FIXED, [0, 0, 0],
                                            list(fpos), [0, 0, 0], list(forn), [0, 0, 0, 1])
        p.changeConstraint(self._reel_cid, maxForce=10000.0)
        if self._pin is not None:
            self._pin_cid = self._make_pin(*self._pin)
        self.segment_length = ds
        self.n = n

    def _remove(self) -> None:
        p = self._p
        for cid in (self._reel_cid, self._pin_cid):
            if cid is not None:
                p.removeConstraint(cid)
        if self.body is not None:
            p.removeBody(self.body)
        self.body = self._reel_cid = self._pin_cid = None

    def build_along(self, points: np.ndarray, reel_orn, uav_orn, length: float, base_vel=None) -> None:
        """Build so the chain follows the polyline ``points`` (N+1, 3) [m] from the reel exit
        to the UAV attachment point (N segments), total length ``length`` [m], UAV attitude
        ``uav_orn``; joint velocities zero."""
        n = len(points) - 1
        prev = np.asarray(reel_orn, float)
        qs, ws = [], []
        for i in range(n):
            d = points[i + 1] - points[i]
            z_prev = quat_to_matrix(prev)[:, 2]
            q_world = quat_multiply(quat_between(z_prev, d), prev)
            qs.append(quat_multiply(quat_conjugate(prev), q_world))
            ws.append(np.zeros(3))
            prev = q_world
        qs.append(quat_multiply(quat_conjugate(prev), np.asarray(uav_orn, float)))
        ws.append(np.zeros(3))
        self._create(n, length / n, points[0], reel_orn, qs, ws, base_vel=base_vel)

    def rebuild(self, length: float) -> None:
        """Rebuild with total length ``length`` [m]: same joint angles and velocities, or the
        shape resampled onto a new segment count (see the module notes)."""
        p = self._p
        n_new = self.segments_for(length)
        pos, orn = p.getBasePositionAndOrientation(self.body)
        vel = p.getBaseVelocity(self.body)
        links = p.getLinkStates(self.body, list(range(self.n + 1)), computeLinkVelocity=1,
                                computeForwardKinematics=1)
        omegas = [np.array(s[7]) for s in links]            # world angular velocities
        base_w = np.array(vel[1])
        if n_new == self.n:
            new_world = self._end_preserving_frames(length, links)
            link_w = omegas
        else:
            pts = np.array([s[4] for s in links])
            cum = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
            targets = np.linspace(0.0, cum[-1], n_new + 1)
            new = np.column_stack([np.interp(targets, cum, pts[:, k]) for k in range(3)])
            new = fabrik(new, pts[0], pts[-1], length / n_new)
            new_world = self._frames_along(new, orn) + [np.array(links[-1][5])]
            # each new segment takes the angular velocity of the old segment at its middle
            mids = 0.5 * (targets[:-1] + targets[1:])
            old_index = np.clip(np.searchsorted(cum, mids) - 1, 0, self.n - 1)
            link_w = [omegas[i] for i in old_index] + [omegas[-1]]
        # all links at once: joint rotation = parent^-1 * child; spherical joint velocity = the
        # child's angular velocity relative to its parent, in the child frame (checked against
        # getLinkState); keeping world rates keeps the motion
        world_q = np.asarray(new_world, float)
        world_w = np.asarray(link_w, float)
        parent_q = np.vstack([np.asarray(orn, float), world_q[:-1]])
        parent_w = np.vstack([base_w, world_w[:-1]])
        qs = quat_multiply(quat_conjugate(parent_q), world_q)
        ws = np.einsum("nji,nj->ni", quat_to_matrix(world_q), world_w - parent_w)
        self._create(n_new, length / n_new, pos, orn, qs, ws, base_vel=vel)
        self.rebuilds += 1

    def _frames_along(self, points: np.ndarray, base_orn) -> list[np.ndarray]:
        """World orientations of segments following ``points`` (N+1, 3), minimal twist."""
        prev = np.asarray(base_orn, float)
        out = []
        for i in range(len(points) - 1):
            z_prev = quat_to_matrix(prev)[:, 2]
            prev = quat_multiply(quat_between(z_prev, points[i + 1] - points[i]), prev)
            out.append(prev)
        return out

    def _end_preserving_frames(self, length: float, states, iterations: int = 4) -> list[np.ndarray]:
        """World orientations of the links (segments, then the UAV) for the chain at the new
        ``length`` [m] that keep the UAV end where it is as far as the length allows.

        Rebuilding with unchanged joint angles would move the end along the chord by about the
        length change. Instead the old nodes are fitted to the new segment length between the
        fixed reel exit and the old end point by a few FABRIK passes (forward-and-backward reaching
        inverse kinematics), which changes the shape as little as it can: paying out adds sag,
        reeling in takes it out. A (nearly) taut tether (chord within ``TAUT_SLACK`` of its
        length) keeps its joint angles instead: its end moves with the winch, pulling the UAV in
        or letting it out, as a taut cable does. Each segment is then turned
        by the small rotation from its old to its new direction, so twist, and with it the meaning
        of the world angular velocities the joints are rebuilt from, is consistent.
        """
        n = self.n
        ds = length / n
        pts = np.array([s[4] for s in states])
        world = [np.array(s[5]) for s in states]            # link frame orientations
        chord = float(np.linalg.norm(pts[-1] - pts[0]))
        if chord > (1.0 - TAUT_SLACK) * self.length:
            # (nearly) taut: bending a straight chain to keep its end would kink it and ring its
            # zig-zag mode; scale it instead (the end moves with the winch, as a taut cable does)
            return world
        nodes = fabrik(pts, pts[0], pts[-1], ds, iterations)
        turn = quats_between(np.diff(pts, axis=0), np.diff(nodes, axis=0))
        new_world = list(quat_multiply(turn, np.asarray(world[:n], float)))
        new_world.append(world[n])                           # the UAV keeps its attitude
        return new_world

    # ---------------------------------------------------------------- pin (validation)
    def _make_pin(self, pos, orn) -> int:
        pb = self._pb
        cid = self._p.createConstraint(self.body, self.uav_link, -1, -1, pb.JOINT_FIXED, [0, 0, 0],
                                       [0, 0, 0], list(pos), [0, 0, 0, 1], list(orn))
        self._p.changeConstraint(cid, maxForce=10000.0)
        return cid

    def pin_uav(self, pinned: bool) -> None:
        """Weld the UAV to the world where it is (or release it)."""
        if pinned and self._pin is None:
            pos, orn = self.uav_pose()
            self._pin = (pos.tolist(), orn.tolist())
            self._pin_cid = self._make_pin(*self._pin)
        elif not pinned and self._pin is not None:
            if self._pin_cid is not None:
                self._p.removeConstraint(self._pin_cid)
            self._pin = None
            self._pin_cid = None

    @property
    def pinned(self) -> bool:
        """Whether the UAV is welded to the world."""
        return self._pin is not None

    @property
    def length(self) -> float:
        """Current built (true) length [m]."""
        return self.segment_length * self.n

    # ---------------------------------------------------------------- read
    def uav_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """UAV centre of mass [m] and attitude (x, y, z, w) in ``map``."""
        s = self._get_link_state(self.body, self.uav_link)
        return np.array(s[0]), np.array(s[1])

    def uav_state(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """UAV position [m], attitude (x, y, z, w), velocity [m/s], angular velocity [rad/s]
        (world frame)."""
        s = self._p.getLinkState(self.body, self.uav_link, computeLinkVelocity=1)
        return np.array(s[0]), np.array(s[1]), np.array(s[6]), np.array(s[7])

    def points(self) -> np.ndarray:
        """Node positions in ``map`` [m], (N+1, 3): reel exit first, UAV attachment point last."""
        states = self._p.getLinkStates(self.body, list(range(self.n + 1)))
        return np.array([s[4] for s in states])

    def tension_reel(self) -> float:
        """Force the chain pulls on the reel [N] (magnitude of the first joint's reaction)."""
        f = self._get_joint_multidof(self.body, 0)[2]
        return float(math.sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]))

    def tension_uav(self) -> float:
        """Force between the tether end and the UAV [N] (reaction of the UAV's joint)."""
        f = self._p.getJointStateMultiDof(self.body, self.uav_link)[2]
        return float(math.sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]))

    def base_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Reel exit pose in ``map``: position [m], quaternion (x, y, z, w)."""
        pos, orn = self._p.getBasePositionAndOrientation(self.body)
        return np.array(pos), np.array(orn)

    def apply_uav_wrench(self, forces_body: np.ndarray, positions_body: np.ndarray,
                         torque_body: np.ndarray, force_world: np.ndarray) -> None:
        """Apply rotor forces (body frame, (k, 3) [N]) at body-frame points ((k, 3) [m] from the
        centre of mass), a body torque [N m] and a world-frame force at the centre of mass [N].
        Forces last one physics step (PyBullet clears them after each step).

        Applied as their resultant: one force at the centre of mass and one torque (each rotor's
        ``r x f`` added to ``torque_body``), which is what PyBullet makes of forces at points on
        one link; two calls instead of six."""
        body, link = self.body, self.uav_link
        com, orn = self._get_link_state(body, link)[:2]
        (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = quat_to_matrix(orn).tolist()
        fx = fy = fz = 0.0
        mx, my, mz = (float(v) for v in torque_body)
        for (ax, ay, az), (px, py, pz) in zip(np.asarray(forces_body, float).tolist(),
                                              np.asarray(positions_body, float).tolist()):
            fx += ax
            fy += ay
            fz += az
            mx += py * az - pz * ay
            my += pz * ax - px * az
            mz += px * ay - py * ax
        wx, wy, wz = (float(v) for v in force_world)
        world = self._pb.WORLD_FRAME
        self._apply_force(body, link, [r00 * fx + r01 * fy + r02 * fz + wx, r10 * fx + r11 * fy + r12 * fz + wy,
                                       r20 * fx + r21 * fy + r22 * fz + wz], list(com), world)
        self._apply_torque(body, link, [r00 * mx + r01 * my + r02 * mz, r10 * mx + r11 * my + r12 * mz,
                                        r20 * mx + r21 * my + r22 * mz], world)
