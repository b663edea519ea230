"""The publishing side of sim_node: every state stream and the events, from core snapshots.

``StatePublisher`` owns the publishers (names from ``aerobee_sim.interface.topics``, QoS from
``aerobee_sim.ros.qos``), the messages it reuses tick after tick (``publish()`` serialises at
once), the per-topic counts, and the conversion of a core ``Snapshot`` (NED / FRD) into ROS
messages (ENU / FLU) through ``aerobee_sim.interface.conversions``. It holds no physics; the sensor
errors are the core models' (``aerobee_sim.sensors.suite``: IMU, barometer, GNSS). sim_node
(``aerobee_sim.ros.sim_node``) and its core scheduler decide when, and which streams
(``topics.STREAM_TOPICS``); this module only how.
"""
from __future__ import annotations

import json
import math
from typing import Any, Iterable

from builtin_interfaces.msg import Time as TimeMsg
from geometry_msgs.msg import PoseStamped, TwistStamped, Vector3Stamped
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import FluidPressure, Imu, NavSatFix, NavSatStatus, Temperature
from rclpy.event_handler import PublisherEventCallbacks
from std_msgs.msg import Float64, String

from aerobee_sim.results.json_safe import finite_or_none
from aerobee_sim.interface import conversions, topics
from aerobee_sim.ros.qos import publisher_qos, stream_qos
from aerobee_sim.simulation.realtime import StateRefused

try:  # tf2_msgs ships with a ROS installation, not with the PyPI wheels.
    from geometry_msgs.msg import TransformStamped
    from tf2_msgs.msg import TFMessage
    HAVE_TF2_MSGS = True
except ImportError:  # pragma: no cover - depends on the environment
    HAVE_TF2_MSGS = False

__all__ = ['StatePublisher', 'StepperOutput', 'NotPublishable', 'EXACT_VARIANCE', 'HAVE_TF2_MSGS',
           'stamp_from_seconds', 'seconds_from_stamp', 'event_state', 'finite_or_none']

#: Variance [SI unit^2] put on the covariance diagonals of noise-free streams. They are the exact
#: model state, but an all-zero covariance means "unknown" in sensor_msgs (Imu, FluidPressure,
#: Temperature), so a tiny positive value says "known and exact" instead.
EXACT_VARIANCE = 1e-12


class NotPublishable(ValueError):
    """A state that cannot be published (non-finite position, velocity or attitude)."""


def sec_nanosec(t_s: float) -> tuple[int, int]:
    """(sec, nanosec) of builtin_interfaces/Time for a sim time [s], rounded to the nearest
    nanosecond."""
    return divmod(int(round(t_s * 1e9)), 1_000_000_000)


def stamp_from_seconds(t_s: float) -> TimeMsg:
    """builtin_interfaces/Time of a sim time [s] (``sec_nanosec``)."""
    sec, nanosec = sec_nanosec(t_s)
    return TimeMsg(sec=sec, nanosec=nanosec)


def seconds_from_stamp(stamp: Any) -> float:
    """Sim time [s] of a builtin_interfaces/Time."""
    return stamp.sec + stamp.nanosec * 1e-9


def _diag3(variance: Iterable[float]) -> list[float]:
    v = list(variance)
    return [v[0], 0.0, 0.0, 0.0, v[1], 0.0, 0.0, 0.0, v[2]]


def _diag6(variance: float) -> list[float]:
    return [variance if i % 7 == 0 else 0.0 for i in range(36)]


class StatePublisher:
    """Publishers and reusable messages of every sim_node stream (see the module docstring).

    Parameters
    ----------
    node : rclpy.node.Node
        The node the publishers belong to.
    settings : aerobee_sim.interface.params.Settings
        ``publish_clock``, ``publish_tf``, ``reliable_streams``.
    sensors : aerobee_sim.sensors.suite.SensorSuite
        The core sensor models that measure each published sample (IMU, barometer, GNSS).
    frames : (str, str, str)
        The world, body and IMU frame ids in use (prefixed: ``topics.frame_id``).
    bodies : sequence of str
        The separated bodies that get a ``<body>/odom`` publisher (``topics.separated_bodies``).
    """

    def __init__(self, node: Any, settings: Any, sensors: Any, frames: tuple[str, str, str],
                 bodies: Iterable[str] = ()) -> None:
        world, body, imu_frame = frames
        self._node = node
        self._sensors = sensors
        self._frames = frames
        self._sensor_qos = stream_qos(bool(settings['reliable_streams']))
        #: {topic name: messages published since the node started} (reset does not clear it).
        self.published: dict[str, int] = {}
        #: {topic name: readers this node's writer is matched with now}: the writer's own DDS
        #: matched status, which decides whether a reliable, volatile sample reaches a reader.
        self.readers_matched: dict[str, int] = {}

        def create(msg_type: Any, name: str, qos: Any) -> Any:
            self.readers_matched[name] = 0
            return node.create_publisher(
                msg_type, name, qos,
                event_callbacks=PublisherEventCallbacks(matched=self._on_matched(name)))

        q = publisher_qos
        self.pub_clock = (create(ClockMsg, topics.CLOCK_TOPIC, q('clock'))
                          if settings['publish_clock'] else None)
        self.pub_tf = (create(TFMessage, topics.TF_TOPIC, q('tf'))
                       if settings['publish_tf'] and HAVE_TF2_MSGS else None)
        # REP 2003: reliable by default (matches reliable and best-effort subscribers);
        # reliable_streams:=false offers best effort (qos_profile_sensor_data).
        sensor = stream_qos(bool(settings['reliable_streams']))
        self.pub_static_p = create(FluidPressure, topics.STATIC_PRESSURE_TOPIC, sensor)
        self.pub_temp = create(Temperature, topics.TEMPERATURE_TOPIC, sensor)
        self.pub_dyn_p = create(FluidPressure, topics.DYNAMIC_PRESSURE_TOPIC, sensor)
        self.pub_floats = [(name, create(Float64, name, sensor), field_name)
                           for name, field_name in (
                               (topics.DENSITY_TOPIC, 'density_kg_m3'),
                               (topics.SPEED_OF_SOUND_TOPIC, 'speed_of_sound_m_s'),
                               (topics.MACH_TOPIC, 'mach'),
                               (topics.ALPHA_TOTAL_TOPIC, 'alpha_total_rad'),
                               (topics.PHI_AERO_TOPIC, 'phi_aero_rad'))]
        self.pub_wind = create(Vector3Stamped, topics.AIR_WIND_TOPIC, sensor)
        self.pub_imu = create(Imu, topics.IMU_TOPIC, sensor)
        self.pub_navsat = create(NavSatFix, topics.NAVSAT_TOPIC, sensor)
        self.pub_twist = create(TwistStamped, topics.TWIST_TOPIC, sensor)
        self.pub_pose = create(PoseStamped, topics.POSE_TOPIC, sensor)
        self.pub_odom = create(Odometry, topics.ODOM_TOPIC, sensor)
        self.pub_events = create(String, topics.EVENTS_TOPIC, q('events'))
        self._create = create
        #: {body: Odometry publisher of topics.body_odom_topic(body)}
        self.pub_bodies: dict[str, Any] = {}
        self.add_bodies(bodies)
        for spec in topics.PUBLISHED:
            if spec.name not in topics.OPTIONAL:
                self.published[spec.name] = 0
        if self.pub_clock is not None:
            self.published[topics.CLOCK_TOPIC] = 0
        if self.pub_tf is not None:
            self.published[topics.TF_TOPIC] = 0

        # Messages are reused tick after tick: publish() serialises at once. The streams of one
        # instant share one stamp object, set once per instant (``publish_state``).
        self._stamp = TimeMsg()
        self._msg_clock = ClockMsg()
        self._msg_static_p = FluidPressure()
        self._msg_temp = Temperature()
        self._msg_dyn_p = FluidPressure()
        self._msg_float = Float64()
        self._msg_imu = Imu()
        self._msg_wind = Vector3Stamped()
        self._msg_wind.header.frame_id = world
        self._msg_twist = TwistStamped()
        self._msg_navsat = NavSatFix()
        self._msg_navsat.header.frame_id = body
        self._msg_navsat.status.service = NavSatStatus.SERVICE_GPS
        self._msg_pose = PoseStamped()
        self._msg_odom = Odometry()
        for msg in (self._msg_static_p, self._msg_temp, self._msg_dyn_p, self._msg_twist):
            msg.header.frame_id = body
        self._msg_imu.header.frame_id = imu_frame
        self._msg_pose.header.frame_id = world
        self._msg_odom.header.frame_id = world
        self._msg_odom.child_frame_id = body
        for msg in (self._msg_static_p, self._msg_dyn_p, self._msg_temp):
            msg.variance = EXACT_VARIANCE
        self._msg_imu.orientation_covariance = _diag3((EXACT_VARIANCE,) * 3)
        self._fix_covariance = _diag3((EXACT_VARIANCE,) * 3)
        self._msg_body_odom = Odometry()
        self._msg_body_odom.header.frame_id = world
        self._msg_body_odom.pose.covariance = _diag6(EXACT_VARIANCE)
        self._msg_body_odom.twist.covariance = _diag6(EXACT_VARIANCE)
        self._msg_odom.pose.covariance = _diag6(EXACT_VARIANCE)
        self._msg_odom.twist.covariance = _diag6(EXACT_VARIANCE)
        if self.pub_tf is not None:
            self._msg_transform = TransformStamped()
            self._msg_transform.header.frame_id = world
            self._msg_transform.child_frame_id = body
            self._msg_tf = TFMessage()
            self._msg_tf.transforms = [self._msg_transform]
        self._msg_clock.clock = self._stamp
        for msg in self._stamped():
            msg.header.stamp = self._stamp
        self._fix_status = None      # the status the fix message's covariance is set for

    def _stamped(self) -> list[Any]:
        """The messages of the state streams (whose header carries the instant's stamp)."""
        out = [self._msg_static_p, self._msg_temp, self._msg_dyn_p, self._msg_wind,
               self._msg_imu, self._msg_navsat, self._msg_twist, self._msg_pose, self._msg_odom]
        if self.pub_tf is not None:
            out.append(self._msg_transform)
        return out

    def stop_clock(self) -> bool:
        """Stop publishing /clock for good (another node publishes it): the publisher is
        destroyed, so the graph shows the sources left. Returns whether it was publishing."""
        if self.pub_clock is None:
            return False
        self._node.destroy_publisher(self.pub_clock)
        self.pub_clock = None
        return True

    def add_bodies(self, bodies: Iterable[str]) -> None:
        """An Odometry publisher ``<body>/odom`` for each separated body not published yet
        (created before the flight, so a subscriber has matched by the separation)."""
        for name in bodies:
            if name not in self.pub_bodies:
                topic = topics.body_odom_topic(name)
                self.pub_bodies[name] = self._create(Odometry, topic, self._sensor_qos)
                self.published[topic] = 0

    def set_sensor_error(self, spec: Any) -> None:
        """Honest covariances of the sensor models' spec (``SensorSuiteSpec``): IMU bias +
        white noise, E[e^2] = b^2 + sigma^2 per axis (squares, so the same in FRD and FLU); the
        barometer's sigma^2 + b^2; the GNSS diag(sigma_h^2, sigma_h^2, sigma_v^2) ENU. A zero
        becomes EXACT_VARIANCE (0 would mean "unknown")."""
        imu = spec.imu
        self._msg_imu.linear_acceleration_covariance = _diag3(
            max(v, EXACT_VARIANCE) for v in imu.accel_mean_square_error_m2_s4)
        self._msg_imu.angular_velocity_covariance = _diag3(
            max(v, EXACT_VARIANCE) for v in imu.gyro_mean_square_error_rad2_s2)
        self._msg_static_p.variance = max(spec.barometer.mean_square_error_pa2, EXACT_VARIANCE)
        self._fix_covariance = _diag3(max(v, EXACT_VARIANCE)
                                      for v in spec.gnss.covariance_enu_m2)
        self._fix_status = None      # the next fix sets its covariance again

    def _on_matched(self, name: str) -> Any:
        def matched(status: Any) -> None:
            self.readers_matched[name] = status.current_count
        return matched

    def unmatched(self, n_readers: int) -> list[str]:
        """The streams published every tick whatever the settings (``topics.ALWAYS``) whose
        writer is matched with fewer than ``n_readers`` readers now."""
        return [name for name in topics.ALWAYS if self.readers_matched[name] < n_readers]

    def readers(self) -> dict[str, int]:
        """{stream: matched readers} of the streams published every tick (``topics.ALWAYS``)."""
        return {name: self.readers_matched[name] for name in topics.ALWAYS}

    def controller_streams_matched(self) -> bool:
        """Whether the streams a controller reads (odom, air/mach, air/dynamic_pressure) have
        subscribers (lock-step start)."""
        mach = next(pub for name, pub, _f in self.pub_floats if name == topics.MACH_TOPIC)
        return all(p.get_subscription_count() > 0 for p in (self.pub_odom, self.pub_dyn_p, mach))

    def _count(self, name: str) -> None:
        self.published[name] += 1

    def publish_state(self, snap: Any, streams: Iterable[str] = tuple(topics.STREAM_TOPICS)
                      ) -> None:
        """The topics of ``streams`` (``topics.STREAM_TOPICS`` keys: 'clock', 'air', 'imu',
        'navsat', 'odom') for one instant, all stamped ``snap.t_s``, in the order clock, air,
        imu, navsat, odom (``odom`` last).

        Only the streams due are filled, each message field once; the attitude in ROS frames is
        computed once for the IMU and odom (``conversions.q_enu_from_flu_xyzw``).

        Raises
        ------
        NotPublishable
            When the state cannot be turned into messages (non-finite); nothing is published.
        """
        try:
            q_ros = conversions.q_enu_from_flu_xyzw(snap.q_ned_from_body)
        except ValueError as err:   # a non-finite attitude: do not publish garbage
            raise NotPublishable(f'state not publishable at t = {snap.t_s}: {err}') from err
        # The ENU position and FLU velocity are these components reordered and negated: they
        # are finite exactly when these are.
        isfinite = math.isfinite
        for c in (*snap.position_ned_m, *snap.v_body_m_s):
            if not isfinite(c):
                raise NotPublishable(f'state became non-finite at t = {snap.t_s}')
        if not isinstance(streams, tuple):
            streams = tuple(streams)   # tested several times below
        stamp = self._stamp
        stamp.sec, stamp.nanosec = sec_nanosec(snap.t_s)
        published = self.published
        if 'clock' in streams and self.pub_clock is not None:
            self.pub_clock.publish(self._msg_clock)
            published[topics.CLOCK_TOPIC] += 1
        if 'air' in streams:
            self._publish_air(snap, published)
        if 'imu' in streams:
            self._publish_imu(snap, q_ros, published)
        if 'navsat' in streams:
            self._publish_navsat(snap, published)
        if 'odom' in streams:
            self._publish_odom(snap, q_ros, published)

    def _publish_air(self, snap: Any, published: dict[str, int]) -> None:
        msg = self._msg_static_p
        msg.fluid_pressure = float(self._sensors.static_pressure_pa(snap))
        self.pub_static_p.publish(msg)
        published[topics.STATIC_PRESSURE_TOPIC] += 1
        msg = self._msg_temp
        msg.temperature = conversions.kelvin_to_celsius(snap.temperature_k)
        self.pub_temp.publish(msg)
        published[topics.TEMPERATURE_TOPIC] += 1
        msg = self._msg_dyn_p
        msg.fluid_pressure = float(snap.dynamic_pressure_pa)
        self.pub_dyn_p.publish(msg)
        published[topics.DYNAMIC_PRESSURE_TOPIC] += 1
        fmsg = self._msg_float
        for name, pub, field_name in self.pub_floats:
            fmsg.data = float(getattr(snap, field_name))
            pub.publish(fmsg)
            published[name] += 1
        wind = self._msg_wind
        w = wind.vector
        w.x, w.y, w.z = conversions.ned_to_enu(snap.wind_ned_m_s)
        self.pub_wind.publish(wind)
        published[topics.AIR_WIND_TOPIC] += 1

    def _publish_imu(self, snap: Any, q_ros: Any, published: dict[str, int]) -> None:
        imu = self._msg_imu
        o = imu.orientation
        o.x, o.y, o.z, o.w = q_ros
        # A gyro measures the rate wrt inertial space (on a rotating Earth: + omega_e).
        accel_frd, gyro_frd = self._sensors.imu.measure(snap.specific_force_body_m_s2,
                                                        snap.omega_inertial_body_rad_s)
        a = imu.linear_acceleration
        a.x, a.y, a.z = conversions.frd_to_flu(accel_frd)
        g = imu.angular_velocity
        g.x, g.y, g.z = conversions.frd_to_flu(gyro_frd)
        self.pub_imu.publish(imu)
        published[topics.IMU_TOPIC] += 1

    def _publish_navsat(self, snap: Any, published: dict[str, int]) -> None:
        fix = self._msg_navsat
        measured = self._sensors.fix(snap)
        if measured.fix:
            fix.latitude = measured.latitude_deg
            fix.longitude = measured.longitude_deg
            fix.altitude = measured.height_m   # above the WGS 84 ellipsoid (the message says so)
        else:
            # Above an export limit: no solution (sensor_msgs: NaN where a fix has no position).
            fix.latitude = fix.longitude = fix.altitude = math.nan
        if measured.fix != self._fix_status:    # status and covariance change together
            self._fix_status = measured.fix
            if measured.fix:
                fix.status.status = NavSatStatus.STATUS_FIX
                fix.position_covariance = self._fix_covariance
                fix.position_covariance_type = NavSatFix.COVARIANCE_TYPE_DIAGONAL_KNOWN
            else:
                fix.status.status = NavSatStatus.STATUS_NO_FIX
                fix.position_covariance = _diag3((0.0,) * 3)
                fix.position_covariance_type = NavSatFix.COVARIANCE_TYPE_UNKNOWN
        self.pub_navsat.publish(fix)
        published[topics.NAVSAT_TOPIC] += 1

    def _publish_odom(self, snap: Any, q_ros: Any, published: dict[str, int]) -> None:
        position = conversions.ned_to_enu(snap.position_ned_m)
        v_flu = conversions.frd_to_flu(snap.v_body_m_s)
        omega_flu = conversions.frd_to_flu(snap.omega_body_rad_s)
        tw = self._msg_twist.twist
        lin, ang = tw.linear, tw.angular
        lin.x, lin.y, lin.z = v_flu
        ang.x, ang.y, ang.z = omega_flu
        self.pub_twist.publish(self._msg_twist)
        published[topics.TWIST_TOPIC] += 1

        pose = self._msg_pose.pose
        _set_pose(pose.position, pose.orientation, position, q_ros)
        self.pub_pose.publish(self._msg_pose)
        published[topics.POSE_TOPIC] += 1

        if self.pub_tf is not None:
            tf = self._msg_transform.transform
            _set_pose(tf.translation, tf.rotation, position, q_ros)
            self.pub_tf.publish(self._msg_tf)
            published[topics.TF_TOPIC] += 1

        self._fill_odom(self._msg_odom, position, q_ros, v_flu, omega_flu)
        self.pub_odom.publish(self._msg_odom)
        published[topics.ODOM_TOPIC] += 1

    @staticmethod
    def _fill_odom(odom: Any, position: Any, q_ros: Any, v_flu: Any, omega_flu: Any) -> None:
        pose, twist = odom.pose.pose, odom.twist.twist
        _set_pose(pose.position, pose.orientation, position, q_ros)
        lin, ang = twist.linear, twist.angular
        lin.x, lin.y, lin.z = v_flu
        ang.x, ang.y, ang.z = omega_flu

    def publish_body(self, name: str, snap: Any) -> None:
        """One sample of a separated body on ``<name>/odom`` (a body without a publisher is
        not published), stamped with the sample's time; its child frame is
        ``<body frame>_<name>`` so it is not taken for the rocket's own base_link."""
        pub = self.pub_bodies.get(name)
        if pub is None:
            return
        try:
            ros = conversions.ros_kinematics_from_snapshot(snap)
        except ValueError:
            return                      # a broken sample of a body flown apart: skipped
        msg = self._msg_body_odom
        msg.child_frame_id = f'{self._frames[1]}_{name}'
        msg.header.stamp = stamp_from_seconds(snap.t_s)
        self._fill_odom(msg, ros.position_enu_m, ros.q_enu_from_flu_xyzw, ros.v_flu_m_s,
                        ros.omega_flu_rad_s)
        pub.publish(msg)
        self._count(topics.body_odom_topic(name))

    def publish_event(self, name: str, t_s: float, snap: Any, message: str = '',
                      with_counts: bool = False) -> None:
        """One events message: the JSON object of docs/ros_interface.md (``with_counts``: with
        the published counts, as the impact and error events carry them)."""
        payload: dict[str, Any] = {topics.EVENT_KEY_EVENT: name, topics.EVENT_KEY_T_S: float(t_s),
                                   'message': str(message or '')}
        if snap is not None:
            try:
                payload.update(event_state(snap))
            except Exception as err:  # noqa: BLE001 - a broken state still gets its event out
                payload['state_error'] = str(err)
        if with_counts:
            payload[topics.EVENT_KEY_PUBLISHED] = dict(self.published)
        # Strict JSON (null, not NaN) so any JSON reader can parse the events.
        self.pub_events.publish(String(data=json.dumps(finite_or_none(payload), allow_nan=False)))
        self._count(topics.EVENTS_TOPIC)



class StepperOutput:
    """What the core stepper (``realtime.RealTimeStepper``) hands out, to the publishers and the
    node's logger, in order; a state that cannot be published is refused to the core
    (``realtime.StateRefused``), which then publishes an error event and halts."""

    #: The streams whose messages read only the fields of the core's ``outputs.Motion`` (the
    #: stamp, the position, the attitude, the body velocity and rates, the IMU's inputs): at an
    #: instant where only these are due the core hands out its cheaper motion state
    #: (test/ros/test_publish_motion.py checks the messages are the snapshot's).
    motion_streams = ('clock', 'imu', 'odom')

    def __init__(self, streams: StatePublisher, logger: Any) -> None:
        self._streams = streams
        self._logger = logger

    def state(self, snap: Any, streams: tuple[str, ...]) -> None:
        try:
            self._streams.publish_state(snap, streams)
        except NotPublishable as err:
            raise StateRefused(str(err)) from err

    def body_state(self, name: str, snap: Any) -> None:
        self._streams.publish_body(name, snap)

    def event(self, name: str, t_s: float, snap: Any, message: str, final: bool) -> None:
        self._streams.publish_event(name, t_s, snap, message, final)
        self._logger.info(f'event {name} at t = {float(t_s):.3f} s')

    def log(self, level: str, message: str) -> None:
        # One call site per severity: rclpy refuses a severity change at one call site.
        if level == 'error':
            self._logger.error(message)
        elif level == 'warning':
            self._logger.warning(message)
        else:
            self._logger.info(message)


def _set_pose(point: Any, quaternion: Any, position: Any, q_xyzw: Any) -> None:
    """A Point / Vector3 and a Quaternion field set to an ENU position and an xyzw rotation
    (the pose of odom and pose, the transform of /tf)."""
    point.x, point.y, point.z = position
    quaternion.x, quaternion.y, quaternion.z, quaternion.w = q_xyzw


def event_state(snap: Any) -> dict[str, Any]:
    """The state values carried by an events message (SI; core and ROS frames named)."""
    n, e, d = snap.position_ned_m
    vn, ve, vd = snap.velocity_ned_m_s
    return {
        'phase': snap.phase,
        'altitude_m': float(snap.altitude_m),
        'latitude_deg': float(snap.latitude_deg),
        'longitude_deg': float(snap.longitude_deg),
        'position_ned_m': [float(n), float(e), float(d)],
        'position_enu_m': list(conversions.ned_to_enu(snap.position_ned_m)),
        'velocity_ned_m_s': [float(vn), float(ve), float(vd)],
        'speed_m_s': math.sqrt(vn * vn + ve * ve + vd * vd),
        'range_m': math.hypot(n, e),
        'mach': float(snap.mach),
        'dynamic_pressure_pa': float(snap.dynamic_pressure_pa),
        'mass_kg': float(snap.mass_kg),
        'thrust_n': float(snap.thrust_n),
        'euler_rad': [float(a) for a in snap.euler_rad],
        'spin_rate_rad_s': float(snap.spin_rate_rad_s),
        'alpha_total_rad': float(snap.alpha_total_rad),
    }
