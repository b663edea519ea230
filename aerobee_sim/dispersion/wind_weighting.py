"""Wind weighting: the launcher elevation and azimuth that bring a stage's impact back to its
no-wind point (or to a given target) under a measured wind profile.

Two answers, both with the full 6-DOF model:

1. **Wind-weighting factors, by simulation** (the range method): for each altitude layer, the
   impact displacement per m/s of a wind blowing toward north and toward east in that layer alone
   (a 2x2 sensitivity per layer, flown at ``unit_wind_m_s`` and divided by it). The weighting
   factor of a layer is its share of the along-wind displacement of a constant wind (the factors
   add up to 1, up to the model's non-linearity). The sounding's mean wind in each layer times the
   sensitivities predicts the wind's displacement; the launcher sensitivity (the displacement
   per degree of launcher tilt toward north and toward east, flown) turns it into the settings.
2. **Direct solve**: Newton iterations on the launcher tilt with the measured wind in the model,
   from the wind-weighting answer, with the launcher sensitivity as the first Jacobian and
   Broyden updates, until the miss is below ``tol_m``.

The launcher setting is handled as a tilt vector (90 deg - elevation) (cos az, sin az) [deg],
north and east, which is well conditioned near the vertical where azimuth alone is not.
Both residual misses (the flights at the settings of each method under the measured wind) are
reported with the uncorrected miss (the nominal settings under that wind).
"""
from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from aerobee_sim.config import ConfigError, load_scenario
from aerobee_sim.environment.wind import ProfileWind
from aerobee_sim.simulation.batch import run_flight

#: default layer boundaries [m above the launcher]
DEFAULT_LAYERS_M = (0.0, 150.0, 300.0, 600.0, 1000.0, 2000.0, 3000.0, 5000.0, 7000.0, 10000.0,
                    13000.0, 16000.0, 20000.0, 25000.0, 30000.0)
_CALM = {'profile': [[0.0, 0.0, 0.0]]}


def tilt_from(elevation_deg: float, azimuth_deg: float) -> np.ndarray:
    t = 90.0 - elevation_deg
    a = math.radians(azimuth_deg)
    return np.array([t * math.cos(a), t * math.sin(a)])


def settings_from(tilt) -> tuple[float, float]:
    t = math.hypot(tilt[0], tilt[1])
    return 90.0 - t, math.degrees(math.atan2(tilt[1], tilt[0])) % 360.0


@dataclass
class WindWeighting:
    stage: str
    target_m: tuple[float, float]                 # east, north
    nominal_settings: tuple[float, float]         # elevation, azimuth
    layers: list[dict]
    launcher_sensitivity: list[list[float]]       # d(east, north)/d(tilt north, tilt east) [m/deg]
    uncorrected_impact_m: tuple[float, float]
    predicted_displacement_m: tuple[float, float]
    ww_settings: tuple[float, float]
    ww_impact_m: tuple[float, float]
    direct_settings: tuple[float, float]
    direct_impact_m: tuple[float, float]
    direct_iterations: int
    flights: int
    history: list = field(default_factory=list)

    def miss(self, impact) -> float:
        return math.hypot(impact[0] - self.target_m[0], impact[1] - self.target_m[1])

    @property
    def uncorrected_miss_m(self) -> float:
        return self.miss(self.uncorrected_impact_m)

    @property
    def ww_miss_m(self) -> float:
        return self.miss(self.ww_impact_m)

    @property
    def direct_miss_m(self) -> float:
        return self.miss(self.direct_impact_m)

    def to_dict(self) -> dict:
        return {
            'stage': self.stage, 'target_east_m': self.target_m[0],
            'target_north_m': self.target_m[1],
            'nominal': {'elevation_deg': self.nominal_settings[0],
                        'azimuth_deg': self.nominal_settings[1]},
            'uncorrected': {'impact_east_m': self.uncorrected_impact_m[0],
                            'impact_north_m': self.uncorrected_impact_m[1],
                            'miss_m': self.uncorrected_miss_m},
            'wind_weighting': {'elevation_deg': self.ww_settings[0],
                               'azimuth_deg': self.ww_settings[1],
                               'predicted_wind_displacement_east_m':
                                   self.predicted_displacement_m[0],
                               'predicted_wind_displacement_north_m':
                                   self.predicted_displacement_m[1],
                               'impact_east_m': self.ww_impact_m[0],
                               'impact_north_m': self.ww_impact_m[1],
                               'residual_miss_m': self.ww_miss_m},
            'direct': {'elevation_deg': self.direct_settings[0],
                       'azimuth_deg': self.direct_settings[1],
                       'impact_east_m': self.direct_impact_m[0],
                       'impact_north_m': self.direct_impact_m[1],
                       'residual_miss_m': self.direct_miss_m,
                       'iterations': self.direct_iterations},
            'launcher_sensitivity_m_per_deg_tilt': {
                'east_per_tilt_north': self.launcher_sensitivity[0][0],
                'east_per_tilt_east': self.launcher_sensitivity[0][1],
                'north_per_tilt_north': self.launcher_sensitivity[1][0],
                'north_per_tilt_east': self.launcher_sensitivity[1][1]},
            'layers': self.layers, 'flights': self.flights, 'direct_history': self.history,
        }


class _Flyer:
    """Flies the scenario with launcher settings and a wind override; counts the flights."""

    def __init__(self, scenario_path, stage: str | None, overrides=None):
        self.path = Path(scenario_path)
        self.overrides = dict(overrides or {})
        base = load_scenario(self.path, self.overrides)
        self.base = base
        names = [s.name for s in base.vehicle.stages]
        self.stage = stage or names[-1]
        if self.stage not in names:
            raise ConfigError(f'--stage {self.stage}: the vehicle has {", ".join(names)}')
        self.nominal = (base.launch.elevation_deg, base.launch.azimuth_deg)
        self.count = 0

    def impact(self, settings, wind) -> tuple[float, float]:
        o = dict(self.overrides)
        o.update({'launch.elevation_deg': float(settings[0]),
                  'launch.azimuth_deg': float(settings[1]), 'wind': wind})
        scenario = load_scenario(self.path, o)
        result = run_flight(scenario, record_dt_s=10.0,
                            with_snapshots=False)
        self.count += 1
        ev = result.event('impact') if self.stage == scenario.vehicle.top.name else next(
            (s.impact for s in result.separated if s.name == self.stage), None)
        if ev is None:
            raise RuntimeError(f'no impact of {self.stage} (ended by {result.ended_by})')
        n, e, _ = ev.snapshot.position_ned_m
        return float(e), float(n)


def _layer_wind(h0: float, h1: float, toward_north: float, toward_east: float,
                ground_m: float, edge_m: float = 1.0):
    """A profile blowing (toward_north, toward_east) between h0 and h1 above the ground only."""
    speed = math.hypot(toward_north, toward_east)
    frm = math.degrees(math.atan2(-toward_east, -toward_north)) % 360.0
    rows = []
    lo, hi = ground_m + h0, ground_m + h1
    if h0 > 0.0:
        rows.append([lo - edge_m, 0.0, frm])
    rows.append([lo if h0 > 0.0 else lo - 1000.0, speed, frm])
    rows.append([hi, speed, frm])
    rows.append([hi + edge_m, 0.0, frm])
    return {'profile': rows}


def layer_means(wind: ProfileWind, layers, ground_m: float, n: int = 50):
    """Mean (toward north, toward east) wind [m/s] of a profile in each layer."""
    out = []
    for h0, h1 in zip(layers, layers[1:]):
        hs = ground_m + np.linspace(h0, h1, n)
        v = np.array([wind.velocity_ned(h)[:2] for h in hs])
        out.append((float(v[:, 0].mean()), float(v[:, 1].mean())))
    return out


def wind_weighting(scenario_path, sounding_csv, *, stage: str | None = None, target=None,
                   layers=DEFAULT_LAYERS_M, unit_wind_m_s: float = 5.0, tilt_step_deg: float = 0.5,
                   tol_m: float = 1.0, max_iterations: int = 8, overrides=None) -> WindWeighting:
    """Both answers for a sounding (CSV: height_m, speed_m_s, from_deg; heights above the
    ellipsoid, as a scenario's ``wind.sounding_csv``). ``target``: (east, north) [m] from the
    launcher, default the stage's no-wind impact."""
    fly = _Flyer(scenario_path, stage, overrides)
    measured = {'sounding_csv': str(Path(sounding_csv).resolve())}
    wind_spec = load_scenario(fly.path, {**fly.overrides, 'wind': measured}).wind
    profile = ProfileWind(wind_spec.heights_m, wind_spec.speeds_m_s, wind_spec.from_deg)
    ground = fly.base.launch.height_m
    nominal = fly.nominal
    tilt0 = tilt_from(*nominal)
    calm_impact = fly.impact(nominal, _CALM)
    target = tuple(calm_impact) if target is None else (float(target[0]), float(target[1]))
    # launcher sensitivity: d(impact)/d(tilt) in still air, central differences
    jac = np.zeros((2, 2))
    for j in range(2):
        d = np.zeros(2)
        d[j] = tilt_step_deg
        plus = np.array(fly.impact(settings_from(tilt0 + d), _CALM))
        minus = np.array(fly.impact(settings_from(tilt0 - d), _CALM))
        jac[:, j] = (plus - minus) / (2.0 * tilt_step_deg)
    # per-layer wind sensitivities [m per m/s]
    means = layer_means(profile, layers, ground)
    rows = []
    predicted = np.zeros(2)
    for (h0, h1), (wn, we) in zip(zip(layers, layers[1:]), means):
        k_n = (np.array(fly.impact(nominal, _layer_wind(h0, h1, unit_wind_m_s, 0.0, ground)))
               - calm_impact) / unit_wind_m_s
        k_e = (np.array(fly.impact(nominal, _layer_wind(h0, h1, 0.0, unit_wind_m_s, ground)))
               - calm_impact) / unit_wind_m_s
        contribution = k_n * wn + k_e * we
        predicted += contribution
        rows.append({'bottom_m': h0, 'top_m': h1,
                     'east_per_north_wind': float(k_n[0]), 'north_per_north_wind': float(k_n[1]),
                     'east_per_east_wind': float(k_e[0]), 'north_per_east_wind': float(k_e[1]),
                     'wind_toward_north_m_s': wn, 'wind_toward_east_m_s': we,
                     'displacement_east_m': float(contribution[0]),
                     'displacement_north_m': float(contribution[1])})
    # weighting factors: each layer's share of the along-wind displacement of a constant wind
    along = [0.5 * (r['north_per_north_wind'] + r['east_per_east_wind']) for r in rows]
    total = sum(along)
    for r, a in zip(rows, along):
        r['weighting_factor'] = a / total if total else math.nan
    # wind-weighting settings: cancel the predicted displacement (and any offset of the target)
    offset = np.array(calm_impact) - np.array(target)
    dtilt = -np.linalg.solve(jac, predicted + offset)
    ww = nominal if not dtilt.any() else settings_from(tilt0 + dtilt)
    uncorrected = fly.impact(nominal, measured)
    ww_impact = fly.impact(ww, measured) if ww != nominal else uncorrected
    # direct solve (Broyden from the wind-weighting answer)
    tilt, impact = tilt0 + dtilt, np.array(ww_impact)
    b = jac.copy()
    history = [{'elevation_deg': ww[0], 'azimuth_deg': ww[1],
                'miss_m': float(np.hypot(*(impact - target)))}]
    settings, it = ww, 0
    while history[-1]['miss_m'] > tol_m and it < max_iterations:
        it += 1
        step = -np.linalg.solve(b, impact - np.array(target))
        new_tilt = tilt + step
        settings = settings_from(new_tilt)
        new_impact = np.array(fly.impact(settings, measured))
        dy = new_impact - impact
        b += np.outer(dy - b @ step, step) / float(step @ step)
        tilt, impact = new_tilt, new_impact
        history.append({'elevation_deg': settings[0], 'azimuth_deg': settings[1],
                        'miss_m': float(np.hypot(*(impact - target)))})
    return WindWeighting(fly.stage, target, nominal, rows, jac.tolist(), tuple(uncorrected),
                         tuple(predicted.tolist()), tuple(ww), tuple(ww_impact), tuple(settings),
                         tuple(impact.tolist()), it, fly.count, history)


def write_outputs(ww: WindWeighting, out: Path, title: str = '') -> list[Path]:
    """wind_weighting.json, layers.csv and wind_weighting.png in ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    (out / 'wind_weighting.json').write_text(json.dumps(ww.to_dict(), indent=2) + '\n')
    cols = list(ww.layers[0])
    with open(out / 'layers.csv', 'w', newline='') as f:
        w = csv.writer(f)
        w.writerow(cols)
        for r in ww.layers:
            w.writerow([repr(float(r[c])) for c in cols])
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12.0, 5.0))
    mid = [0.5 * (r['bottom_m'] + r['top_m']) / 1e3 for r in ww.layers]
    hgt = [(r['top_m'] - r['bottom_m']) / 1e3 for r in ww.layers]
    a1.barh(mid, [r['weighting_factor'] for r in ww.layers], height=hgt, color='tab:blue',
            alpha=0.7, edgecolor='k')
    a1.set_xlabel('wind-weighting factor (share of the along-wind displacement)')
    a1.set_ylabel('layer height above the launcher [km]')
    a1.set_title('wind-weighting factors per layer', fontsize=10)
    a1.grid(True, alpha=0.4)
    tgt = np.array(ww.target_m) / 1e3
    for label, p, mk in (('uncorrected', ww.uncorrected_impact_m, 'rx'),
                         (f'wind weighting ({ww.ww_miss_m:.0f} m)', ww.ww_impact_m, 'bs'),
                         (f'direct solve ({ww.direct_miss_m:.1f} m)', ww.direct_impact_m, 'g^')):
        a2.plot(p[0] / 1e3, p[1] / 1e3, mk, ms=9, label=label)
    a2.plot(*tgt, 'k+', ms=16, mew=2, label='target (no-wind impact)')
    a2.set_xlabel('east of the launcher [km]')
    a2.set_ylabel('north of the launcher [km]')
    a2.set_title(f'{ww.stage} impact; uncorrected miss {ww.uncorrected_miss_m / 1e3:.2f} km',
                 fontsize=10)
    a2.legend(fontsize=8)
    a2.grid(True, alpha=0.4)
    a2.set_aspect('equal', adjustable='datalim')
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(out / 'wind_weighting.png', dpi=90)
    plt.close(fig)
    return [out / 'wind_weighting.json', out / 'layers.csv', out / 'wind_weighting.png']


def report(ww: WindWeighting) -> str:
    lines = [f'wind weighting of the {ww.stage} impact, target {ww.target_m[0] / 1e3:.3f} km '
             f'east, {ww.target_m[1] / 1e3:.3f} km north ({ww.flights} flights)',
             f'  {"layer [m]":>15s} {"factor":>7s} {"wind N":>7s} {"wind E":>7s} '
             f'{"dE/dWn":>8s} {"dN/dWn":>8s} {"dE/dWe":>8s} {"dN/dWe":>8s}  [m per m/s]']
    for r in ww.layers:
        lines.append(f'  {r["bottom_m"]:7.0f}-{r["top_m"]:<7.0f} {r["weighting_factor"]:7.3f} '
                     f'{r["wind_toward_north_m_s"]:7.2f} {r["wind_toward_east_m_s"]:7.2f} '
                     f'{r["east_per_north_wind"]:8.1f} {r["north_per_north_wind"]:8.1f} '
                     f'{r["east_per_east_wind"]:8.1f} {r["north_per_east_wind"]:8.1f}')
    n = ww.nominal_settings
    lines += [f'  nominal settings: elevation {n[0]:.3f} deg, azimuth {n[1]:.3f} deg; '
              f'uncorrected miss {ww.uncorrected_miss_m:.1f} m',
              f'  wind weighting:   elevation {ww.ww_settings[0]:.3f} deg, azimuth '
              f'{ww.ww_settings[1]:.3f} deg; residual miss {ww.ww_miss_m:.1f} m',
              f'  direct solve:     elevation {ww.direct_settings[0]:.3f} deg, azimuth '
              f'{ww.direct_settings[1]:.3f} deg; residual miss {ww.direct_miss_m:.2f} m '
              f'({ww.direct_iterations} iterations)']
    return '\n'.join(lines)
