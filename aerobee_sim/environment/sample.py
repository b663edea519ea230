"""One sample of the environment at the vehicle: the atmosphere, gravity and wind it flies in.

Computed once per derivative evaluation (:mod:`aerobee_sim.dynamics.rigid_body`) and carried in
its ``aux`` output, so the forces, the outputs and the events read one consistent sample instead
of evaluating the models again.
"""
from __future__ import annotations

from typing import NamedTuple

from aerobee_sim.environment.atmosphere import air_state, viscosity_pa_s

_new = tuple.__new__
_CALM = (0.0, 0.0, 0.0)
CALM = _CALM            # the inputs' default commanded wind (identity-checked, so shared)


class EnvironmentSample(NamedTuple):
    """SI units; vectors in the Earth model's axes E (the site's NED for the flat Earth)."""

    height_m: float                          # above the WGS84 ellipsoid, true position
    temperature_k: float
    pressure_pa: float
    density_kg_m3: float
    speed_of_sound_m_s: float
    gravity_e_m_s2: tuple[float, float, float]   # gravitation (eq 2.38) at the true position
    wind_e_m_s: tuple[float, float, float]       # air velocity wrt E

    @property
    def viscosity_pa_s(self) -> float:
        """Dynamic viscosity [Pa s] of the sampled temperature (no force reads it, so the
        derivative does not compute it)."""
        return viscosity_pa_s(self.temperature_k)


class Environment:
    """The run's atmosphere and wind models, bound once (US76: thesis section 2.5.1)."""

    def __init__(self, wind, atmosphere_fn=air_state):
        self.wind = wind
        self.atmosphere = atmosphere_fn
        # Still air is known once per run: no call per evaluation to learn that it is zero.
        self._wind_at = None if getattr(wind, 'name', '') == 'calm' else wind.velocity_e

    def sample(self, t_s: float, height_m: float, position_e, gravity_e,
               extra_wind_e=_CALM) -> EnvironmentSample:
        """The environment at the vehicle (height from the Earth model, which also gave g);
        ``extra_wind_e``: a commanded steady wind (E axes) added to the model's."""
        temperature, pressure, density, a_sound = self.atmosphere(height_m)
        wind_at = self._wind_at
        if wind_at is None:
            wind = extra_wind_e
        else:
            wind = wind_at(t_s, height_m, position_e)
            if extra_wind_e is not _CALM:
                wind = (wind[0] + extra_wind_e[0], wind[1] + extra_wind_e[1],
                        wind[2] + extra_wind_e[2])
        # tuple.__new__: half the cost of the NamedTuple's class call, once per evaluation.
        return _new(EnvironmentSample, (height_m, temperature, pressure, density, a_sound,
                                        gravity_e, wind))
