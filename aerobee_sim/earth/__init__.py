"""Earth models: the translational propagators of the equations of motion.

Each Earth model owns the position slice of the state and says, for a position and a velocity in
its own axes E, how the position changes, what acceleration gravity and the frame itself add, and
where the vehicle is (ellipsoidal height, the launch site's local-level axes). The attitude
formulations (:mod:`aerobee_sim.dynamics.attitude`) own the rest; the assembly
(:mod:`aerobee_sim.simulation.model`) combines one of each, so N Earth models and M attitude
formulations cost N + M modules (JSBSim's FGInertial / FGPropagate split).

* :class:`~aerobee_sim.earth.flat_ned.FlatNED` (scenario ``earth: flat``): the thesis' flat,
  non-rotating Earth; E is the launch site's NED frame, treated as inertial, with J2
  gravitation at the true position.
* :class:`~aerobee_sim.earth.wgs84_rotating.WGS84Rotating` (``earth: wgs84_rotating``): E is
  ECEF, rotating, with the Coriolis and centrifugal terms and J2 gravitation.
"""
import math

from aerobee_sim.earth.flat_ned import FlatNED
from aerobee_sim.earth.wgs84_rotating import WGS84Rotating

EARTH_MODELS = {'flat': FlatNED, 'wgs84_rotating': WGS84Rotating}

__all__ = ['FlatNED', 'WGS84Rotating', 'EARTH_MODELS', 'earth_of']


def earth_of(scenario):
    """The scenario's Earth model (``earth:``) at its launch site (``launch:`` latitude,
    longitude [deg] and ellipsoidal height [m]); its ``site`` is the launch site."""
    from aerobee_sim.environment.geodesy import LaunchSite
    launch = scenario.launch
    return EARTH_MODELS[scenario.earth](LaunchSite(
        math.radians(launch.latitude_deg), math.radians(launch.longitude_deg), launch.height_m))
