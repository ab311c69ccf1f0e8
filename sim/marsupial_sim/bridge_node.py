"""ROS 2 node ``sim_bridge``: steps the PyBullet world and speaks the project's topics.

The node owns the simulation loop: it steps :class:`marsupial_sim.simulation.MarsupialSim` at
``speed`` times the wall clock (``speed`` <= 0 or very large: as fast as the machine allows),
publishes ``/clock`` every step and the sensors and ground truth at ``sensor_rate``, and applies
the latest commands before each step. Sim time starts at 0; every message is stamped with it.

Publishes (sensor-data QoS: best effort, depth 10, unless noted):
  ``/clock`` (rosgraph_msgs/Clock, reliable depth 10), ``/tether/state`` (sensor_msgs/JointState:
  ``tether_length`` [m], ``tether_elevation`` [rad], ``tether_azimuth`` [rad] in the reel frame;
  ``effort[0]`` = reel tension [N]), ``/uav/imu`` (sensor_msgs/Imu: orientation of the UAV body
  *relative to the reel frame*, as the sim's tether sensor head reports it -- run the localizer
  with ``imu_reference:=reel``; angular velocity in the body frame), ``/ugv/wheel_states``
  (sensor_msgs/JointState ``left_wheel``/``right_wheel`` encoder angles [rad]),
  ``/sim/ground_truth/{ugv,reel,uav,tether_end}`` (geometry_msgs/PoseStamped in ``map``:
  carrier ``base_link``, reel exit, UAV body, tether attachment point on the UAV -- the point the
  tether localizer estimates; evaluation only), ``/sim/tether`` (nav_msgs/Path in ``map``: the
  tether's chain nodes, reel first, at ``tether_shape_rate`` [Hz] (5); for viewers),
  ``/diagnostics`` (reliable; real-time factor, step count, per-topic published counts as
  ``published./topic`` keys).
Subscribes (reliable, depth 10):
  ``/ugv/wheel_cmd`` (sensor_msgs/JointState ``velocity`` [rad/s] of ``left_wheel``/``right_wheel``,
  from the ugv_carrier node) when ``ugv_input`` = ``wheel_cmd`` (default), or ``/ugv/cmd_vel``
  (geometry_msgs/Twist) when ``ugv_input`` = ``cmd_vel`` (no carrier node). A command older than
  ``cmd_timeout`` [s sim] stops the UGV.
  ``/tether/length_cmd`` (std_msgs/Float64 [m]: length mode), ``/tether/tension_cmd``
  (std_msgs/Float64 [N]: constant-tension mode).
  ``/uav/cmd`` (geometry_msgs/PoseStamped position set point; ``header.frame_id`` ``map`` (or
  empty) or ``odom``, where ``odom`` is the frame the carrier's odometry starts in: the carrier's
  start pose in ``map``; any other frame is rejected with a warning).
  ``/sim/pause`` (std_msgs/Bool, reliable transient local): True holds the sim (``/clock`` keeps
  being published at the held time), False runs it. Parameter ``start_paused`` (false).

Parameters: ``world`` (name or path), ``seed``, ``physics_rate`` [Hz] (240), ``control_rate`` [Hz]
(the sim's default, 60: one step), ``sensor_rate`` [Hz] (half the control rate), ``speed`` (1.0), ``gui`` (false), ``duration`` [s sim]
(0 = run until stopped; otherwise the node exits 0 at that time), ``pause_at`` [s sim] (0 = never;
otherwise the sim pauses itself at that time, as after a ``/sim/pause`` True), ``noise_length`` [m],
``noise_angle`` [rad], ``noise_tension`` [N], ``noise_attitude`` [rad] (defaults: the sim's),
``wind_mean`` [m/s] (3 numbers), ``wind_turbulence`` [m/s], ``reel_mount`` (xyz [m] + rpy [rad]),
``uav_start`` (3 numbers: start offset from the reel, reel frame [m]),
``tether_initial_length`` [m] (0 = the sim's default, 1.15 x the start distance), ``ugv_input``,
``cmd_timeout`` [s] (0.5), ``start_paused``, ``reel_tension_gain`` [m/s/N] (the sim's 0.2: the
constant-tension winch's pay-out speed per newton above the set point; it reels in at
``gain x set point`` at most when the tether goes slack).
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import replace

import numpy as np

from marsupial_sim.config import GustConfig, ReelConfig, SimConfig, UavConfig


def build_config(get) -> SimConfig:
    """A :class:`SimConfig` from parameter values (``get(name, default)``); ValueError names the field."""
    base = SimConfig()
    n = base.noise
    noise = replace(n, reel_encoder_noise_m=float(get("noise_length", n.reel_encoder_noise_m)),
                    angle_noise_rad=float(get("noise_angle", n.angle_noise_rad)),
                    tension_noise_n=float(get("noise_tension", n.tension_noise_n)),
                    imu_attitude_noise_rad=float(get("noise_attitude", n.imu_attitude_noise_rad)))
    for name in ("reel_encoder_noise_m", "angle_noise_rad", "tension_noise_n", "imu_attitude_noise_rad"):
        v = getattr(noise, name)
        if not (math.isfinite(v) and v >= 0):
            raise ValueError(f"noise parameter {name} must be >= 0, got {v}")
    wind = [float(v) for v in get("wind_mean", [0.0, 0.0, 0.0])]
    turb = float(get("wind_turbulence", 0.0))
    if len(wind) != 3:
        raise ValueError("parameter wind_mean: expected 3 numbers [m/s]")
    gusts = replace(GustConfig(), enabled=any(wind) or turb > 0, mean_wind_m_s=tuple(wind),
                    turbulence_std_m_s=turb)
    mount = [float(v) for v in get("reel_mount", list(ReelConfig().mount_xyz_m) + list(ReelConfig().mount_rpy_rad))]
    if len(mount) not in (3, 6):
        raise ValueError("parameter reel_mount: expected xyz [m] or xyz + rpy [rad] (3 or 6 numbers)")
    gain = float(get("reel_tension_gain", ReelConfig().tension_gain_m_s_per_n))
    if not (math.isfinite(gain) and gain > 0):
        raise ValueError(f"parameter reel_tension_gain must be > 0 [m/s/N], got {gain}")
    reel = replace(ReelConfig(), mount_xyz_m=tuple(mount[:3]),
                   mount_rpy_rad=tuple(mount[3:6]) if len(mount) == 6 else (0.0, 0.0, 0.0),
                   tension_gain_m_s_per_n=gain)
    start = [float(v) for v in get("uav_start", list(UavConfig().start_offset_reel_m))]
    if len(start) != 3:
        raise ValueError("parameter uav_start: expected 3 numbers [m]")
    uav = replace(UavConfig(), start_offset_reel_m=tuple(start))
    initial = float(get("tether_initial_length", 0.0))
    tether = replace(base.tether, initial_length_m=initial if initial > 0 else None)
    cfg = replace(base, tether=tether, world=str(get("world", base.world)), seed=int(get("seed", base.seed)),
                  physics_hz=float(get("physics_rate", base.physics_hz)),
                  control_hz=float(get("control_rate", base.control_hz)),
                  noise=noise, gusts=gusts, reel=reel, uav=uav)
    cfg.validate()
    return cfg


def wheel_speeds_to_twist(left: float, right: float, radius: float, track: float) -> tuple[float, float]:
    """Wheel angular speeds [rad/s] -> (forward speed [m/s], yaw rate [rad/s]) of a diff drive."""
    return 0.5 * radius * (left + right), radius * (right - left) / track


def main(args: list[str] | None = None) -> int:
    """Console script ``marsupial-sim-bridge``."""
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    from geometry_msgs.msg import PoseStamped, Twist
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy, HistoryPolicy
    from rclpy.time import Time
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import Imu, JointState
    from std_msgs.msg import Bool, Float64

    from marsupial_core import frames
    from marsupial_core.tether import TETHER_FRAME, TetherReading, encode_tether_state
    from marsupial_core.transforms import quat_to_matrix
    from marsupial_sim.simulation import MarsupialSim

    sensor_qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                            reliability=ReliabilityPolicy.BEST_EFFORT)
    reliable = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)

    class SimBridge(Node):
        def __init__(self) -> None:
            # the bridge IS the clock: it never runs on sim time itself
            super().__init__("sim_bridge")
            decl = {}

            def get(name, default):
                if name not in decl:
                    decl[name] = self.declare_parameter(name, default).value
                return decl[name]

            self.cfg = build_config(get)
            self.speed = float(get("speed", 1.0))
            self.sensor_rate = float(get("sensor_rate", self.cfg.control_hz / 2.0))
            self.duration = float(get("duration", 0.0))
            self.pause_at = float(get("pause_at", 0.0))
            self.cmd_timeout = float(get("cmd_timeout", 0.5))
            self.ugv_input = str(get("ugv_input", "wheel_cmd"))
            gui = bool(get("gui", False))
            paused = bool(get("start_paused", False))
            if self.ugv_input not in ("wheel_cmd", "cmd_vel"):
                raise ValueError(f"parameter ugv_input: expected 'wheel_cmd' or 'cmd_vel', got {self.ugv_input!r}")
            if not (self.sensor_rate > 0):
                raise ValueError("parameter sensor_rate must be > 0 [Hz]")
            ratio = self.cfg.control_hz / self.sensor_rate
            if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
                raise ValueError(f"parameter sensor_rate: {self.sensor_rate} Hz must divide control_rate "
                                 f"{self.cfg.control_hz} Hz")
            self.sensor_every = int(round(ratio))

            from marsupial_sim.client import connect
            try:
                self.client = connect(gui)
            except ValueError as exc:
                raise ValueError(f"parameter {exc}") from None
            self.sim = MarsupialSim(self.client, self.cfg)
            # odom frame = the carrier's start pose (where its odometry starts at zero)
            self.odom_origin = frames.odom_in_map(self.sim.world.ugv_start)
            self.paused = paused
            if gui and self.speed <= 0:
                self.speed = 1.0

            self.pub_clock = self.create_publisher(Clock, "/clock", reliable)
            self.pub_tether = self.create_publisher(JointState, "/tether/state", sensor_qos)
            self.pub_imu = self.create_publisher(Imu, "/uav/imu", sensor_qos)
            self.pub_wheels = self.create_publisher(JointState, "/ugv/wheel_states", sensor_qos)
            self.pub_gt = {k: self.create_publisher(PoseStamped, f"/sim/ground_truth/{k}", sensor_qos)
                           for k in ("ugv", "reel", "uav", "tether_end")}
            self.pub_diag = self.create_publisher(DiagnosticArray, "/diagnostics", reliable)
            from nav_msgs.msg import Path as PathMsg
            self._path_type = PathMsg
            self.pub_tether_shape = self.create_publisher(PathMsg, "/sim/tether", sensor_qos)
            self.shape_every = max(1, int(round(self.cfg.control_hz / float(get("tether_shape_rate", 5.0)))))
            self.counts: dict[str, int] = {}
            if self.ugv_input == "wheel_cmd":
                self.create_subscription(JointState, "/ugv/wheel_cmd", self.on_wheel_cmd, reliable)
            else:
                self.create_subscription(Twist, "/ugv/cmd_vel", self.on_cmd_vel, reliable)
            self.create_subscription(Float64, "/tether/length_cmd", self.on_length_cmd, reliable)
            self.create_subscription(Float64, "/tether/tension_cmd", self.on_tension_cmd, reliable)
            self.create_subscription(PoseStamped, "/uav/cmd", self.on_uav_cmd, reliable)
            self.create_subscription(Bool, "/sim/pause", self.on_pause, latched)
            self.last_ugv_cmd = -math.inf
            self.ugv_moving = False
            self.rejected_cmds = 0
            self.diag_every = max(1, int(round(self.cfg.control_hz)))
            self._types = (Clock, JointState, Imu, PoseStamped, DiagnosticArray, DiagnosticStatus, KeyValue, Time)
            self.get_logger().info(
                f"world {self.cfg.world}, {self.cfg.control_hz:g} Hz steps, sensors {self.sensor_rate:g} Hz, "
                f"speed {'max' if self.speed <= 0 else self.speed}, ugv input /ugv/{self.ugv_input}"
                + (", paused" if self.paused else ""))

        # ------------------------------------------------------------------ commands
        def on_wheel_cmd(self, msg) -> None:
            try:
                il, ir = list(msg.name).index("left_wheel"), list(msg.name).index("right_wheel")
                left, right = float(msg.velocity[il]), float(msg.velocity[ir])
            except (ValueError, IndexError):
                self.rejected_cmds += 1
                self.get_logger().warning("/ugv/wheel_cmd needs velocity for left_wheel and right_wheel",
                                          throttle_duration_sec=5.0)
                return
            u = self.cfg.ugv
            v, w = wheel_speeds_to_twist(left, right, u.wheel_radius_m, u.track_width_m)
            self.sim.set_ugv_cmd(v, w)
            self.last_ugv_cmd = self.sim.time
            self.ugv_moving = True

        def on_cmd_vel(self, msg) -> None:
            self.sim.set_ugv_cmd(float(msg.linear.x), float(msg.angular.z))
            self.last_ugv_cmd = self.sim.time
            self.ugv_moving = True

        def on_length_cmd(self, msg) -> None:
            self.sim.set_reel_length_cmd(float(msg.data))

        def on_tension_cmd(self, msg) -> None:
            self.sim.set_reel_tension_cmd(float(msg.data))

        def on_uav_cmd(self, msg) -> None:
            p = msg.pose.position
            pos = np.array([p.x, p.y, p.z], dtype=float)
            frame = msg.header.frame_id or "map"
            if frame == "odom":
                t0, q0 = self.odom_origin
                pos = t0 + quat_to_matrix(q0) @ pos
            elif frame != "map":
                self.rejected_cmds += 1
                self.get_logger().warning(f"/uav/cmd in frame {frame!r} rejected: use map or odom",
                                          throttle_duration_sec=5.0)
                return
            self.sim.set_uav_setpoint(pos)

        def on_pause(self, msg) -> None:
            if bool(msg.data) != self.paused:
                self.paused = bool(msg.data)
                self.get_logger().info("paused" if self.paused else "running")
                if self.paused:  # final counts for whoever records the run
                    self.publish_diagnostics(0.0)

        # ------------------------------------------------------------------ outputs
        def _stamp(self):
            Time = self._types[7]
            return Time(nanoseconds=int(round(self.sim.time * 1e9))).to_msg()

        def _pub(self, pub, topic: str, msg) -> None:
            pub.publish(msg)
            self.counts[topic] = self.counts.get(topic, 0) + 1

        def publish_clock(self) -> None:
            Clock = self._types[0]
            self._pub(self.pub_clock, "/clock", Clock(clock=self._stamp()))

        def publish_sensors(self) -> None:
            _, JointState, Imu, PoseStamped, *_ = self._types
            stamp = self._stamp()
            s = self.sim.read_sensors()
            js = JointState()
            js.header.stamp = stamp
            js.header.frame_id = TETHER_FRAME
            js.name, js.position, js.effort = encode_tether_state(
                TetherReading(s.tether_length, s.tether_elevation, s.tether_azimuth, s.tension))
            self._pub(self.pub_tether, "/tether/state", js)
            imu = Imu()
            imu.header.stamp = stamp
            imu.header.frame_id = "uav"
            (imu.orientation.x, imu.orientation.y, imu.orientation.z, imu.orientation.w) = s.imu_orientation
            (imu.angular_velocity.x, imu.angular_velocity.y, imu.angular_velocity.z) = s.imu_angular_velocity
            var_a = self.cfg.noise.imu_attitude_noise_rad ** 2
            imu.orientation_covariance = [var_a, 0.0, 0.0, 0.0, var_a, 0.0, 0.0, 0.0, var_a]
            var_g = self.cfg.noise.gyro_noise_rad_s ** 2
            imu.angular_velocity_covariance = [var_g, 0.0, 0.0, 0.0, var_g, 0.0, 0.0, 0.0, var_g]
            imu.linear_acceleration_covariance = [-1.0] + [0.0] * 8  # not provided
            self._pub(self.pub_imu, "/uav/imu", imu)
            wh = JointState()
            wh.header.stamp = stamp
            wh.name = ["left_wheel", "right_wheel"]
            wh.position = [s.wheel_left_angle, s.wheel_right_angle]
            self._pub(self.pub_wheels, "/ugv/wheel_states", wh)
            gt = self.sim.ground_truth()
            attach = np.array(gt.reel_position) + quat_to_matrix(np.array(gt.reel_orientation)) @ \
                np.array(gt.uav_position_reel)
            for key, (pos, orn) in (("ugv", (gt.ugv_position, gt.ugv_orientation)),
                                    ("reel", (gt.reel_position, gt.reel_orientation)),
                                    ("uav", (gt.uav_position, gt.uav_orientation)),
                                    ("tether_end", (tuple(attach), gt.uav_orientation))):
                m = PoseStamped()
                m.header.stamp = stamp
                m.header.frame_id = "map"
                m.pose.position.x, m.pose.position.y, m.pose.position.z = (float(v) for v in pos)
                (m.pose.orientation.x, m.pose.orientation.y, m.pose.orientation.z,
                 m.pose.orientation.w) = (float(v) for v in orn)
                self._pub(self.pub_gt[key], f"/sim/ground_truth/{key}", m)

        def publish_tether_shape(self) -> None:
            PoseStamped = self._types[3]
            path = self._path_type()
            path.header.stamp = self._stamp()
            path.header.frame_id = "map"
            for pt in self.sim.tether_points():
                ps = PoseStamped()
                ps.header = path.header
                ps.pose.position.x, ps.pose.position.y, ps.pose.position.z = (float(v) for v in pt)
                ps.pose.orientation.w = 1.0
                path.poses.append(ps)
            self._pub(self.pub_tether_shape, "/sim/tether", path)

        def publish_diagnostics(self, rtf: float) -> None:
            DiagnosticArray, DiagnosticStatus, KeyValue = self._types[4:7]
            st = DiagnosticStatus(name="sim_bridge: simulation", hardware_id="pybullet",
                                  level=DiagnosticStatus.OK,
                                  message="paused" if self.paused else f"running x{rtf:.2f}")
            values = {"sim_time": f"{self.sim.time:.3f}", "real_time_factor": f"{rtf:.3f}",
                      "reel_mode": self.sim.reel_mode, "reel_length": f"{self.sim.reel_length:.3f}",
                      "rejected_commands": self.rejected_cmds}
            values.update({f"published.{k}": v for k, v in sorted(self.counts.items())})
            st.values = [KeyValue(key=k, value=str(v)) for k, v in values.items()]
            arr = DiagnosticArray(status=[st])
            arr.header.stamp = self._stamp()
            self.pub_diag.publish(arr)

        # ------------------------------------------------------------------ loop
        def run(self, executor) -> int:
            period = self.sim.control_period
            wall0, sim0 = time.monotonic(), self.sim.time
            last_diag_wall, last_diag_sim = wall0, sim0
            steps = 0
            self.publish_clock()
            while rclpy.ok():
                executor.spin_once(timeout_sec=0.0)
                if self.paused:
                    self.publish_clock()
                    executor.spin_once(timeout_sec=0.05)
                    wall0, sim0 = time.monotonic(), self.sim.time
                    continue
                if self.ugv_moving and self.sim.time - self.last_ugv_cmd > self.cmd_timeout:
                    self.sim.set_ugv_cmd(0.0, 0.0)  # command timeout: stop the carrier
                    self.ugv_moving = False
                self.sim.step()
                steps += 1
                self.publish_clock()
                if steps % self.sensor_every == 0:
                    self.publish_sensors()
                if steps % self.shape_every == 0:
                    self.publish_tether_shape()
                if steps % self.diag_every == 0:
                    now = time.monotonic()
                    rtf = (self.sim.time - last_diag_sim) / max(now - last_diag_wall, 1e-9)
                    last_diag_wall, last_diag_sim = now, self.sim.time
                    self.publish_diagnostics(rtf)
                if self.pause_at > 0 and self.sim.time >= self.pause_at - 1e-9 and not self.paused:
                    self.paused = True  # the mission's end: hold the clock there, final counts out
                    self.pause_at = 0.0
                    self.get_logger().info(f"paused at t = {self.sim.time:.3f} s (pause_at)")
                    self.publish_diagnostics(0.0)
                    continue
                if self.duration > 0 and self.sim.time >= self.duration - 1e-9:
                    self.publish_diagnostics(0.0)
                    self.get_logger().info(f"duration {self.duration} s reached")
                    return 0
                if self.speed > 0:
                    target = wall0 + (self.sim.time - sim0) / self.speed
                    while rclpy.ok():
                        remaining = target - time.monotonic()
                        if remaining <= 0:
                            break
                        executor.spin_once(timeout_sec=min(remaining, period))
            return 0

        def close(self) -> None:
            self.sim.close()

    rclpy.init(args=args)
    node = None
    executor = None
    try:
        node = SimBridge()
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        return node.run(executor)
    except (KeyboardInterrupt, ExternalShutdownException):
        return 0
    except ValueError as exc:
        sys.stderr.write(f"marsupial-sim-bridge: {exc}\n")
        return 2
    finally:
        if executor is not None:
            executor.shutdown()
        if node is not None:
            node.close()
            node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    sys.exit(main())
