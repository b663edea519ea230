"""The sensor models of one run, chosen once from their specs: IMU, barometer, GNSS receiver.

A plain core object (no ROS): the ROS node builds it from its parameters
(``aerobee_sim.interface.params.sensor_suite_spec``) and hands each published sample of the truth to
the model of its stream; the models themselves are :mod:`aerobee_sim.sensors.imu`,
:mod:`aerobee_sim.sensors.barometer` and :mod:`aerobee_sim.sensors.gnss`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from aerobee_sim.sensors.barometer import Barometer, BarometerSpec
from aerobee_sim.sensors.gnss import Gnss, GnssFix, GnssSpec
from aerobee_sim.sensors.imu import Imu, ImuSpec

__all__ = ['SensorSuite', 'SensorSuiteSpec']


@dataclass(frozen=True)
class SensorSuiteSpec:
    """The specs of the three models (each validated by its own class)."""

    imu: ImuSpec
    barometer: BarometerSpec
    gnss: GnssSpec


class SensorSuite:
    """The models of a :class:`SensorSuiteSpec`, fed from core snapshots (NED / FRD, SI).

    The IMU's noise stream runs on across :meth:`reset` (a spec change reconfigures it); the
    barometer's lag and the GNSS error restart at reset, each from its seed, so every flight
    after a reset reads the same errors.
    """

    def __init__(self, spec: SensorSuiteSpec) -> None:
        self.spec = spec
        self.imu = Imu(spec.imu)
        self.barometer = Barometer(spec.barometer)
        self.gnss = Gnss(spec.gnss)

    def reconfigure(self, spec: SensorSuiteSpec) -> None:
        """New specs: the IMU reconfigured in place; a changed barometer or GNSS spec builds
        that model again (from its seed)."""
        self.imu.reconfigure(spec.imu)
        if spec.barometer != self.spec.barometer:
            self.barometer = Barometer(spec.barometer)
        if spec.gnss != self.spec.gnss:
            self.gnss = Gnss(spec.gnss)
        self.spec = spec

    def reset(self) -> None:
        """A new flight: the barometer's lag and the GNSS error start again at their seeds."""
        self.barometer.reset()
        self.gnss.reset()

    def static_pressure_pa(self, snap) -> float:
        """One barometer sample [Pa] of the true static pressure at the CG."""
        return self.barometer.measure(snap.pressure_pa)

    def fix(self, snap) -> GnssFix:
        """One GNSS fix of the CG's true geodetic position and ground velocity."""
        return self.gnss.measure(math.radians(snap.latitude_deg), math.radians(snap.longitude_deg),
                                 snap.altitude_m, snap.velocity_ned_m_s)
