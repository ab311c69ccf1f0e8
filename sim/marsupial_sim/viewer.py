"""The PyBullet window as a viewer of a simulation that runs headless.

A PyBullet GUI connection renders the scene whenever about 20 ms have passed since its last frame,
inside whichever API call comes next, and creating bodies there costs a frame or more each. A
simulation that talks to the GUI connection directly (dozens of calls per control period, a
tether multibody rebuilt whenever the reel moves) therefore runs at a few percent of real time
under software OpenGL. So with a GUI client :class:`~marsupial_sim.simulation.MarsupialSim` runs
its physics in a private DIRECT client (the numbers are those of a headless run, bit for bit) and
this viewer mirrors it in the window: visual-only bodies created once (ground, obstacles, each
team's UGV, UAV and one capsule per tether segment slot, up to ``MAX_TETHER_SEGMENTS``), moved to
the physics poses at most ``GuiConfig.view_hz`` times per second of wall time (and never spending
more than half the wall time on the window) with one call per body, and the camera aimed at the
team(s). Nothing is created or removed while the sim runs, so a chain rebuild
costs the window nothing.

Each tether capsule has the nominal segment length (``TetherConfig.segment_length_m``) and sits
centred on its true segment, along it: where the true segments are a little longer or shorter
than nominal, neighbouring capsules leave a gap or overlap of at most ``|L/N - nominal|`` (a few
centimetres at most); unused slots are parked out of sight below the floor.
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np

from marsupial_sim.config import MAX_TETHER_SEGMENTS
from marsupial_sim.tether import quats_between

#: where unused tether capsules wait (out of every world's view) [m]
PARKED_Z_M = -50.0

_COLORS = {"wall": [0.75, 0.72, 0.65, 1], "box": [0.55, 0.4, 0.25, 1], "debris": [0.45, 0.45, 0.42, 1],
           "doorframe": [0.6, 0.5, 0.35, 1]}
_TETHER_RGBA = [0.95, 0.55, 0.1, 1]
_UAV_RGBA = [0.15, 0.15, 0.25, 1]


class TeamVisual:
    """One team's bodies in the viewer (PyBullet body ids in the viewer's client)."""

    def __init__(self, ugv: int, uav: int, segments: list[int]):
        self.ugv = ugv
        self.uav = uav
        self.segments = segments
        self.shown = len(segments)    # segment capsules placed by the last sync


class GuiViewer:
    """Mirror of a :class:`~marsupial_sim.simulation.MarsupialSim` in a GUI client.

    Args:
        client: the GUI ``BulletClient`` (the window); the viewer resets it.
        sim: the simulation to show (its physics client is another one).
    """

    def __init__(self, client, sim):
        import pybullet

        self._pb = pb = pybullet
        self.client = p = client
        self._sim = sim
        cfg = sim.config
        p.resetSimulation()
        p.configureDebugVisualizer(pb.COV_ENABLE_RENDERING, 0)
        if cfg.gui.hide_panes:
            p.configureDebugVisualizer(pb.COV_ENABLE_GUI, 0)
        world = sim.world
        if world.ground:
            p.createMultiBody(0, -1, p.createVisualShape(pb.GEOM_PLANE, rgbaColor=[0.8, 0.8, 0.8, 1]), [0, 0, 0])
        for box in world.obstacles:
            vis = p.createVisualShape(pb.GEOM_BOX, halfExtents=box.half_extents,
                                      rgbaColor=_COLORS.get(box.kind, [0.5, 0.5, 0.5, 1]))
            p.createMultiBody(0, -1, vis, box.center, p.getQuaternionFromEuler([0, 0, box.yaw]))
        if not cfg.gui.shadows:
            p.configureDebugVisualizer(pb.COV_ENABLE_SHADOWS, 0)
        self.teams: list[TeamVisual] = [self._build_team(t) for t in sim.teams]
        self._period = 1.0 / cfg.gui.view_hz
        self._next_sync = -math.inf
        self.syncs = 0
        self.sync()
        p.configureDebugVisualizer(pb.COV_ENABLE_RENDERING, 1)

    def maybe_sync(self) -> bool:
        """:meth:`sync` if ``1 / view_hz`` of wall time, and twice as long as the last update took,
        have passed since the last one began (the window renders inside its API calls, so fewer
        calls mean fewer frames: a sim running faster than real time, or a slow renderer, skips
        frames instead of waiting for them). Returns whether it synced."""
        start = time.monotonic()
        if start < self._next_sync:
            return False
        self.sync()
        took = time.monotonic() - start
        # at most view_hz updates a second, and the window's frames never take more than half
        # the wall time: on a slow renderer the window drops frames, the sim keeps its pace
        self._next_sync = start + max(self._period, 2.0 * took)
        return True

    def _build_team(self, team) -> TeamVisual:
        import pybullet_data

        p, pb = self.client, self._pb
        if team.ground_station:
            vis = p.createVisualShape(pb.GEOM_BOX, halfExtents=[0.1, 0.1, 0.04], visualFramePosition=[0, 0, 0.04],
                                      rgbaColor=[0.2, 0.3, 0.6, 1])
            ugv = p.createMultiBody(0, -1, vis, [0, 0, PARKED_Z_M])
        else:
            path = str(Path(pybullet_data.getDataPath()) / "husky" / "husky.urdf")
            ugv = p.loadURDF(path, [0, 0, PARKED_Z_M], useFixedBase=True, flags=pb.URDF_MERGE_FIXED_LINKS)
        half = team._chain._uav_box_half  # noqa: SLF001  (the physics UAV's collision box)
        uav_vis = p.createVisualShape(pb.GEOM_BOX, halfExtents=[half[0], half[1], 0.02], rgbaColor=_UAV_RGBA)
        uav = p.createMultiBody(0, -1, uav_vis, [0, 0, PARKED_Z_M])
        tc = team.config.tether
        seg_vis = p.createVisualShape(pb.GEOM_CAPSULE, radius=max(0.5 * tc.diameter_m, 0.006),
                                      length=tc.segment_length_m, rgbaColor=_TETHER_RGBA)
        segments = [p.createMultiBody(0, -1, seg_vis, [0, 0, PARKED_Z_M]) for _ in range(MAX_TETHER_SEGMENTS)]
        return TeamVisual(ugv, uav, segments)

    def sync(self) -> None:
        """Move every visual body to its physics pose now, and aim the camera."""
        p = self.client
        self.syncs += 1
        for team, vis in zip(self._sim.teams, self.teams):
            pos, orn = team.ugv_com_pose()
            p.resetBasePositionAndOrientation(vis.ugv, pos, orn)
            uav_pos, uav_orn, _, _ = team.uav_state()
            p.resetBasePositionAndOrientation(vis.uav, uav_pos.tolist(), uav_orn.tolist())
            pts = team.tether_points()
            d = np.diff(pts, axis=0)
            mids = 0.5 * (pts[:-1] + pts[1:])
            z = np.tile([0.0, 0.0, 1.0], (len(d), 1))
            quats = quats_between(z, d)
            shown = vis.shown
            for k, body in enumerate(vis.segments):
                if k < len(d):
                    p.resetBasePositionAndOrientation(body, mids[k].tolist(), quats[k].tolist())
                elif k < shown:                      # shown last time, not now: park it
                    p.resetBasePositionAndOrientation(body, [0.0, 0.0, PARKED_Z_M], [0, 0, 0, 1])
            vis.shown = len(d)
        self._sim.follow_camera()
