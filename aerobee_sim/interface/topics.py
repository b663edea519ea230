"""Topic, service and event names of the aerobee_sim ROS 2 interface, with their types.

Shared by ``sim_node`` (publisher) and ``recorder_node`` (subscriber); documented in
docs/ros_interface.md. This module is pure data: it imports no ROS package at import time, so it
can be used where only the names are needed. ``TopicSpec.msg_type()`` imports the message class on
demand.

Names are relative (no leading slash) so the node namespace applies
(``--ros-args -r __ns:=/rocket1``) and the usual remapping works (``-r odom:=truth/odom``); only
``/clock`` and ``/tf`` are absolute, as ROS requires.

Conventions (REP 103/105/145): the world frame (parameter ``world_frame_id``, default ``odom``) is
ENU at the launch point; the body frame (``body_frame_id``, default ``base_link``) is FLU at the CG
with x along the rocket axis toward the nose.
Every frame id a node publishes or checks is ``frame_id(prefix, name)``, the prefix that of the
parameter ``frame_prefix`` (default from the node's namespace: ``/rocket1`` -> ``rocket1/``), so
several rockets share one /tf tree without their frames colliding.

Stable interface: the recorder imports ``PUBLISHED``, ``BY_NAME``, the ``*_TOPIC`` constants,
``EVENT_NAMES`` and ``EVENT_KEY_*``. Add entries; never rename or retype existing ones.
"""
from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import Any

# The core's event names (one source; the module imports nothing but dataclasses and typing).
from aerobee_sim.simulation import events as _core_events

__all__ = [
    'TopicSpec', 'ServiceSpec',
    'ODOM_TOPIC', 'POSE_TOPIC', 'TWIST_TOPIC', 'IMU_TOPIC', 'NAVSAT_TOPIC',
    'STATIC_PRESSURE_TOPIC', 'TEMPERATURE_TOPIC', 'DYNAMIC_PRESSURE_TOPIC', 'DENSITY_TOPIC',
    'SPEED_OF_SOUND_TOPIC', 'MACH_TOPIC', 'ALPHA_TOTAL_TOPIC', 'PHI_AERO_TOPIC', 'AIR_WIND_TOPIC',
    'EVENTS_TOPIC', 'RUN_INFO_TOPIC', 'RUN_INFO_SPEC', 'RECORDED', 'CLOCK_TOPIC', 'TF_TOPIC', 'DIAGNOSTICS_TOPIC', 'DIAGNOSTICS_SPEC', 'SPIN_COMMAND_TOPIC', 'DISTURBANCE_TOPIC', 'WIND_TOPIC',
    'FIN_COMMAND_TOPIC', 'RATE_COMMAND_TOPIC',
    'RESET_SERVICE', 'PAUSE_SERVICE', 'LAUNCH_SERVICE', 'RESET_SIMULATION_SERVICE',
    'PAUSE_PHYSICS_SERVICE', 'UNPAUSE_PHYSICS_SERVICE',
    'PUBLISHED', 'PER_TICK', 'OPTIONAL', 'ALWAYS', 'SUBSCRIBED', 'SERVICES', 'BY_NAME', 'EVENTS_SPEC',
    'EVENT_NAMES', 'EVENT_KEY_EVENT', 'EVENT_KEY_T_S', 'EVENT_KEY_PUBLISHED',
    'import_type', 'FRAME_PREFIX_FROM_NAMESPACE', 'frame_prefix', 'frame_prefix_problem',
    'frame_id', 'endpoint_nodes', 'STREAM_TOPICS', 'BODY_ODOM_SUFFIX', 'body_odom_topic',
    'body_odom_spec', 'separated_bodies', 'recorded_spec',
]

# --- topic names (relative unless ROS fixes them) -------------------------------------------------
#: KEEP_LAST depth of the events topic (latched: a late subscriber gets every event).
EVENTS_DEPTH = 50
#: KEEP_LAST depth of the reliable state streams: a reliable subscriber may lag this many ticks
#: before the publisher overwrites a sample it has not acknowledged.
SENSOR_DEPTH = 100

ODOM_TOPIC = 'odom'
POSE_TOPIC = 'pose'
TWIST_TOPIC = 'twist'
IMU_TOPIC = 'imu'
NAVSAT_TOPIC = 'navsat/fix'
STATIC_PRESSURE_TOPIC = 'air/static_pressure'
TEMPERATURE_TOPIC = 'air/temperature'
DYNAMIC_PRESSURE_TOPIC = 'air/dynamic_pressure'
DENSITY_TOPIC = 'air/density'
SPEED_OF_SOUND_TOPIC = 'air/speed_of_sound'
MACH_TOPIC = 'air/mach'
ALPHA_TOTAL_TOPIC = 'air/alpha_total'
PHI_AERO_TOPIC = 'air/phi_aero'
AIR_WIND_TOPIC = 'air/wind'
EVENTS_TOPIC = 'events'
#: sim_node's description of the run (scenario, parameters, namespace, version), latched
RUN_INFO_TOPIC = 'run_info'
CLOCK_TOPIC = '/clock'
TF_TOPIC = '/tf'
DIAGNOSTICS_TOPIC = '/diagnostics'
SPIN_COMMAND_TOPIC = 'spin_command'
DISTURBANCE_TOPIC = 'disturbance'
WIND_TOPIC = 'wind'
FIN_COMMAND_TOPIC = 'fin_command'
#: autopilot_node's subscription (not sim_node's): the commanded rates, docs/ros_interface.md
RATE_COMMAND_TOPIC = 'rate_command'

#: The services under the names and types of Gazebo's gazebo_ros_init (std_srvs/Empty), so a
#: Gazebo-aware tool drives sim_node as it drives Gazebo ...
RESET_SIMULATION_SERVICE = 'reset_simulation'
PAUSE_PHYSICS_SERVICE = 'pause_physics'
UNPAUSE_PHYSICS_SERVICE = 'unpause_physics'
#: ... and aliases with a reply (std_srvs Trigger / SetBool: success and a message).
RESET_SERVICE = 'reset'
PAUSE_SERVICE = 'pause'
LAUNCH_SERVICE = 'launch'


# --- frame ids -----------------------------------------------------------------------------------
#: ``frame_prefix`` value meaning "the node's namespace": ``/rocket1`` -> ``rocket1/``, the root
#: namespace -> '' (the frames of a single rocket stay ``odom`` and ``base_link``).
FRAME_PREFIX_FROM_NAMESPACE = 'auto'


def frame_prefix_problem(value: str) -> str | None:
    """Why ``value`` is not a usable ``frame_prefix`` (None when it is): 'auto', '' or a name
    ending in '/' without a leading '/' (tf2 refuses frame ids that start with one) or blanks."""
    if value in (FRAME_PREFIX_FROM_NAMESPACE, ''):
        return None
    if value.startswith('/'):
        return f"{value!r} starts with '/' (tf2 frame ids do not); write e.g. 'rocket1/'"
    if not value.endswith('/'):
        return (f"{value!r} does not end with '/'; write e.g. 'rocket1/' "
                f"('' = no prefix, '{FRAME_PREFIX_FROM_NAMESPACE}' = from the namespace)")
    if any(c.isspace() for c in value) or '//' in value:
        return f'{value!r} holds a blank or an empty name part'
    return None


def frame_prefix(value: str, namespace: str) -> str:
    """The prefix in use: ``value``, or for 'auto' the namespace without its leading '/' and with
    a trailing one ('/rocket1' -> 'rocket1/', '/a/b' -> 'a/b/', '/' -> '')."""
    if value != FRAME_PREFIX_FROM_NAMESPACE:
        return value
    ns = namespace.strip('/')
    return f'{ns}/' if ns else ''


def frame_id(prefix: str, name: str) -> str:
    """The frame id a node publishes and checks: ``prefix + name`` (the one place that builds
    one; robot_state_publisher's ``frame_prefix`` rule)."""
    return prefix + name


def endpoint_nodes(infos: Any) -> list[str]:
    """Fully qualified node names of graph endpoints (``Node.get_publishers_info_by_topic``), one
    per endpoint, those whose node discovery has not named yet (rmw's ``_NODE_NAME_UNKNOWN_``)
    left out."""
    return [f"{info.node_namespace.rstrip('/')}/{info.node_name}" for info in infos
            if not info.node_name.startswith('_NODE_NAME_UNKNOWN')]


def import_type(type_name: str) -> Any:
    """Import a ROS interface class from its full name, e.g. ``'nav_msgs/msg/Odometry'``.

    Raises
    ------
    ValueError
        If ``type_name`` is not of the form ``package/msg|srv/Name``.
    """
    parts = type_name.split('/')
    if len(parts) != 3 or parts[1] not in ('msg', 'srv'):
        raise ValueError(f'type_name {type_name!r} is not of the form package/msg/Name')
    module = importlib.import_module(f'{parts[0]}.{parts[1]}')
    return getattr(module, parts[2])


@dataclass(frozen=True)
class TopicSpec:
    """One topic of the interface.

    Attributes
    ----------
    name : str
        Topic name as created by the node (relative unless it starts with '/').
    type_name : str
        Full ROS type name, ``package/msg/Name`` (the form rosbag2 and ``rosbags`` use).
    qos : str
        QoS class, a key of ``aerobee_sim.ros.qos.PUBLISHER_QOS``: 'sensor', 'events', 'clock',
        'tf', 'latched' or 'command'.
    unit : str
        SI unit of the payload ('' when the message carries several quantities or none).
    frame : str
        Frame of the data: 'world' (ENU, ``world_frame_id``), 'body' (FLU, ``body_frame_id``),
        'imu' (``imu_frame_id``) or '' when frameless.
    stamped : bool
        True when the message has a ``header`` stamped with the sim time of the tick.
    description : str
        What the payload is.
    """

    name: str
    type_name: str
    qos: str
    unit: str
    frame: str
    stamped: bool
    description: str

    def msg_type(self) -> Any:
        """The rclpy message class (imported on demand)."""
        return import_type(self.type_name)


@dataclass(frozen=True)
class ServiceSpec:
    """One service of the interface (name relative, type ``package/srv/Name``)."""

    name: str
    type_name: str
    description: str
    #: The service this one is an alias of ('' when none): the same effect, another type.
    alias_of: str = ''

    def srv_type(self) -> Any:
        """The rclpy service class (imported on demand)."""
        return import_type(self.type_name)


_F64 = 'std_msgs/msg/Float64'

#: Streams published once per publish tick, in publish order: every stream of a tick carries the
#: same stamp, and ``odom`` comes LAST so a subscriber can join the latest unstamped Float64 values
#: to the odom row.
PER_TICK: tuple[TopicSpec, ...] = (
    TopicSpec(CLOCK_TOPIC, 'rosgraph_msgs/msg/Clock', 'clock', 's', '', False,
              'Sim time (published only when publish_clock is true); first in a tick so '
              'use_sim_time nodes see the new time before the data stamped with it.'),
    TopicSpec(STATIC_PRESSURE_TOPIC, 'sensor_msgs/msg/FluidPressure', 'sensor', 'Pa', 'body', True,
              'Static pressure at the CG altitude as the barometer model reads it (first-order '
              'lag, bias, noise; the truth with its parameters at 0); variance = noise^2 + '
              'bias^2 (1e-12 Pa^2 when both are 0).'),
    TopicSpec(TEMPERATURE_TOPIC, 'sensor_msgs/msg/Temperature', 'sensor', 'degC', 'body', True,
              'Ambient static temperature at the CG altitude, degrees Celsius (variance 0).'),
    TopicSpec(DYNAMIC_PRESSURE_TOPIC, 'sensor_msgs/msg/FluidPressure', 'sensor', 'Pa', 'body', True,
              'Dynamic pressure 0.5*rho*V^2 of the air-relative velocity (variance 0).'),
    TopicSpec(DENSITY_TOPIC, _F64, 'sensor', 'kg/m^3', '', False, 'Ambient air density.'),
    TopicSpec(SPEED_OF_SOUND_TOPIC, _F64, 'sensor', 'm/s', '', False, 'Ambient speed of sound.'),
    TopicSpec(MACH_TOPIC, _F64, 'sensor', '1', '', False, 'Flight Mach number.'),
    TopicSpec(ALPHA_TOTAL_TOPIC, _F64, 'sensor', 'rad', '', False,
              'Total angle of attack (angle between the rocket axis and the air-relative '
              'velocity).'),
    TopicSpec(PHI_AERO_TOPIC, _F64, 'sensor', 'rad', '', False,
              'Aerodynamic roll angle (orientation of the crossflow plane about the rocket axis), '
              'core FRD convention.'),
    TopicSpec(AIR_WIND_TOPIC, 'geometry_msgs/msg/Vector3Stamped', 'sensor', 'm/s', 'world', True,
              'The wind at the CG in use now (velocity of the air relative to the ground: the '
              "scenario's profile plus any wind command), ENU in world_frame_id."),
    TopicSpec(IMU_TOPIC, 'sensor_msgs/msg/Imu', 'sensor', '', 'imu', True,
              'REP 145 IMU at the CG: specific force [m/s^2] and inertial angular rate [rad/s] in '
              'FLU, orientation of the body relative to the ENU world frame.'),
    TopicSpec(NAVSAT_TOPIC, 'sensor_msgs/msg/NavSatFix', 'sensor', 'deg, m', 'body', True,
              'Geodetic (WGS84) latitude, longitude and ellipsoidal height of the CG as the GNSS '
              'model fixes it (Gauss-Markov error in metres; the truth with its parameters at '
              '0), position_covariance diag(sigma_h^2, sigma_h^2, sigma_v^2) ENU m^2 '
              '(DIAGONAL_KNOWN; 1e-12 when 0); STATUS_NO_FIX with NaN position and covariance '
              'UNKNOWN above gnss_max_speed_m_s or gnss_max_height_m.'),
    TopicSpec(TWIST_TOPIC, 'geometry_msgs/msg/TwistStamped', 'sensor', '', 'body', True,
              'Velocity [m/s] and angular velocity [rad/s] of base_link, in base_link (FLU).'),
    TopicSpec(POSE_TOPIC, 'geometry_msgs/msg/PoseStamped', 'sensor', 'm', 'world', True,
              'Pose of base_link (the CG) in the ENU world frame.'),
    TopicSpec(TF_TOPIC, 'tf2_msgs/msg/TFMessage', 'tf', '', 'world', True,
              'world_frame_id -> body_frame_id transform (only when tf2_msgs is importable).'),
    TopicSpec(ODOM_TOPIC, 'nav_msgs/msg/Odometry', 'sensor', '', 'world', True,
              'Pose in world_frame_id (ENU), twist in child_frame_id = body_frame_id (FLU). '
              'Published LAST in every tick.'),
)

#: The topics of each output stream (``params.STREAM_RATE_PARAMETERS`` sets each one's rate).
STREAM_TOPICS: dict[str, tuple[str, ...]] = {
    'clock': (CLOCK_TOPIC,),
    'air': (STATIC_PRESSURE_TOPIC, TEMPERATURE_TOPIC, DYNAMIC_PRESSURE_TOPIC, DENSITY_TOPIC,
            SPEED_OF_SOUND_TOPIC, MACH_TOPIC, ALPHA_TOTAL_TOPIC, PHI_AERO_TOPIC, AIR_WIND_TOPIC),
    'imu': (IMU_TOPIC,),
    'navsat': (NAVSAT_TOPIC,),
    'odom': (TWIST_TOPIC, POSE_TOPIC, TF_TOPIC, ODOM_TOPIC),
}

#: Topics that exist only under a condition: /clock (publish_clock), /tf (tf2_msgs importable).
OPTIONAL: frozenset[str] = frozenset({CLOCK_TOPIC, TF_TOPIC})

#: The streams published in every tick whatever the settings, in publish order.
ALWAYS: tuple[str, ...] = tuple(spec.name for spec in PER_TICK if spec.name not in OPTIONAL)

EVENTS_SPEC = TopicSpec(
    EVENTS_TOPIC, 'std_msgs/msg/String', 'events', '', '', False,
    'One JSON object per flight event (see EVENT_NAMES and docs/ros_interface.md); '
    'reliable + transient local so a late subscriber still receives them.')

#: Both nodes' 1 Hz health report (aerobee_sim.interface.health); not recorded, not in PUBLISHED.
DIAGNOSTICS_SPEC = TopicSpec(
    DIAGNOSTICS_TOPIC, 'diagnostic_msgs/msg/DiagnosticArray', 'diagnostics', '', '', True,
    'One DiagnosticStatus a second from each node (keys in docs/ros_interface.md and '
    'docs/recorder.md).')

#: Everything sim_node may publish.
PUBLISHED: tuple[TopicSpec, ...] = PER_TICK + (EVENTS_SPEC,)

#: sim_node's run description (aerobee_sim.results.run_info), published at start-up and after
#: every parameter change; latched, so a recorder started later still receives it. Not counted
#: in the impact event's ``published`` counts (a latched topic re-delivers its last message).
RUN_INFO_SPEC = TopicSpec(
    RUN_INFO_TOPIC, 'std_msgs/msg/String', 'latched', '', '', False,
    'One JSON object: package and version, node and namespace, every sim_node parameter, the '
    'scenario as flown (docs/ros_interface.md); reliable + transient local, depth 1.')

#: Everything recorder_node subscribes to and records whatever the vehicle: PUBLISHED and the run
#: description; besides, the ``<body>/odom`` of each body the run description lists
#: (``separated_bodies``; ``recorded_spec``).
RECORDED: tuple[TopicSpec, ...] = PUBLISHED + (RUN_INFO_SPEC,)


def recorded_spec(name: str) -> TopicSpec:
    """The spec of a recorded topic: one of RECORDED, or a separated body's ``<body>/odom``
    (``body_odom_spec``). KeyError for any other name."""
    spec = BY_NAME.get(name)
    if spec is not None:
        return spec
    body, _, suffix = name.rpartition('/')
    if body and suffix == BODY_ODOM_SUFFIX and '/' not in body:
        return body_odom_spec(body)
    raise KeyError(name)

#: Everything sim_node subscribes to.
SUBSCRIBED: tuple[TopicSpec, ...] = (
    TopicSpec(SPIN_COMMAND_TOPIC, _F64, 'command', 'rad/s', 'body', False,
              'Commanded roll rate about the rocket axis (FLU x); |value| <= max_spin_rad_s.'),
    TopicSpec(DISTURBANCE_TOPIC, 'geometry_msgs/msg/WrenchStamped', 'command', '', 'body', True,
              'Disturbance force [N] and torque [N m] at the CG in the body frame (header.frame_id '
              'must equal body_frame_id), held until replaced; a zero wrench clears it.'),
    TopicSpec(WIND_TOPIC, 'geometry_msgs/msg/Vector3Stamped', 'command', 'm/s', 'world', True,
              'A steady wind in the world frame (ENU, header.frame_id = world_frame_id), the '
              "velocity of the air, added to the scenario's wind profile until replaced; a zero "
              'vector clears it. |wind| <= max_wind_m_s.'),
    TopicSpec(FIN_COMMAND_TOPIC, 'sensor_msgs/msg/JointState', 'command', 'rad', '', True,
              'Deflections of the all-moving panels (position, one per panel in the fin set\'s '
              'order, name empty or the panel names), held until replaced; header.stamp = the '
              'sim time of the control period (lock-step). Only for a vehicle with control '
              'surfaces; |value| <= the actuator\'s max_deflection_deg.'),
)

_EMPTY = 'std_srvs/srv/Empty'
SERVICES: tuple[ServiceSpec, ...] = (
    ServiceSpec(RESET_SIMULATION_SERVICE, _EMPTY, 'Back to the initial state at t = 0 (Gazebo).'),
    ServiceSpec(PAUSE_PHYSICS_SERVICE, _EMPTY, 'Pause stepping and publishing (Gazebo).'),
    ServiceSpec(UNPAUSE_PHYSICS_SERVICE, _EMPTY, 'Resume from the same sim time (Gazebo).'),
    ServiceSpec(RESET_SERVICE, 'std_srvs/srv/Trigger', 'Back to the initial state at t = 0.',
                alias_of=RESET_SIMULATION_SERVICE),
    ServiceSpec(PAUSE_SERVICE, 'std_srvs/srv/SetBool', 'data=true pauses stepping, false resumes.',
                alias_of=f'{PAUSE_PHYSICS_SERVICE} / {UNPAUSE_PHYSICS_SERVICE}'),
    ServiceSpec(LAUNCH_SERVICE, 'std_srvs/srv/Trigger', 'Ignite (when auto_launch is false).'),
)

#: Topic specs by name, published and subscribed.
BY_NAME: dict[str, TopicSpec] = {spec.name: spec for spec in RECORDED + SUBSCRIBED}

# --- events ---------------------------------------------------------------------------------------
#: Values of the "event" key of an events message, in the order they normally occur; with a
#: recovery section and structural limits also payload_separation, <canopy>_deploy,
#: <canopy>_disreef, payload_impact, <body>_structural_limit.
EVENT_NAMES: tuple[str, ...] = _core_events.EVENT_NAMES + _core_events.RECOVERY_EVENT_NAMES
#: A lower stage named S gives S_burnout, S_separation and S_impact (``booster_*`` for the
#: two-stage Aerobee 150A, whose lower stage is named booster).
#: Keys every events JSON object has: event name and sim time [s]. Other keys (state values in SI,
#: core and ROS frames) are documented in docs/ros_interface.md.
EVENT_KEY_EVENT = 'event'
EVENT_KEY_T_S = 't_s'
#: In 'impact' and 'error' events: {topic name: messages published since the node started} (not
#: cleared by the reset service; the events topic counts the messages before this one).
EVENT_KEY_PUBLISHED = 'published'


# --- separated bodies ------------------------------------------------------------------------------
#: ``<body>/odom``: the state of a body flown apart (a lower stage after its separation, the
#: payload after its own), published by sim_node beside ``odom`` (the body flying on). Not in
#: PUBLISHED: which exist depends on the vehicle (``separated_bodies``).
BODY_ODOM_SUFFIX = 'odom'


def body_odom_topic(body: str) -> str:
    """The odom topic of a separated body: ``booster/odom``, ``payload/odom``."""
    return f'{body}/{BODY_ODOM_SUFFIX}'


def body_odom_spec(body: str) -> TopicSpec:
    """The TopicSpec of ``body_odom_topic(body)`` (same frames and QoS as ``odom``)."""
    return TopicSpec(body_odom_topic(body), 'nav_msgs/msg/Odometry', 'sensor', '', 'world', True,
                     f'The {body} after it separated: a point mass (position in world_frame_id '
                     'ENU, velocity along child_frame_id x, orientation the identity: a point '
                     'mass has none), one message per sample of its flight (every 0.1 s of sim '
                     'time) stamped with that sample\'s time.')


def separated_bodies(vehicle: Any) -> tuple[str, ...]:
    """The bodies of a vehicle that fly apart: each lower stage, and the payload when the
    vehicle has a recovery section (the names viz_node subscribes to)."""
    names = [stage.name for stage in vehicle.stages[:-1]]
    if getattr(vehicle, 'recovery', None) is not None:
        names.append('payload')
    return tuple(names)
