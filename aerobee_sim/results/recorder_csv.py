"""The recorder's CSV time history: columns, a SIGKILL-tolerant writer, a reader, flight statistics.

One row per odometry sample, joined with the latest IMU, atmosphere and air-data samples at or
before its stamp (each stream has its own rate: ``imu_t_s`` and ``air_data_t_s`` say which samples
a row holds).
Every column name carries its unit and, for vectors, its frame (``<quantity>_<axis>_<frame>_<unit>``):

* ``enu`` world ENU at the launch point (REP 103/105 ``odom``), ``flu`` body FLU at the CG and
  ``imu`` the IMU frame (FLU at the CG): the values exactly as sim_node published them;
* ``ned`` / ``frd``: the same state converted back to the core frames with
  ``aerobee_sim.interface.conversions`` (Euler angles 3-2-1 from NED to FRD, as in the core Snapshot).

A cell is empty when no joined sample was there (counted as a join mismatch in summary.json).
docs/recorder.md lists every column.

Durability: rows are buffered in memory and written with one ``os.write`` of whole lines followed by
``os.fsync`` on every ``flush()``; a write the disk cuts short is truncated back to the last complete
line. The recorder flushes them only after the bag holds their messages
(:class:`aerobee_sim.results.run_files.RunFiles`). ``read_csv`` refuses a partial last line (naming
it) rather than dropping it silently.

No rclpy here: the module is shared by the ROS recorder and any offline tool.
"""
from __future__ import annotations

import math
import os
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

__all__ = ['Column', 'COLUMNS', 'COLUMN_NAMES', 'CsvWriter', 'PartialLineError', 'read_csv', 'plot_columns',
           'FlightStats', 'row_as_dict']


@dataclass(frozen=True)
class Column:
    """One CSV column: name (with unit and frame), unit, frame and meaning."""

    name: str
    unit: str
    frame: str
    description: str


COLUMNS: tuple[Column, ...] = (
    Column('t_s', 's', '', 'sim time: odom header stamp'),
    # odom as published (ROS frames)
    Column('pos_x_enu_m', 'm', 'ENU', 'CG position east of the launch point (odom pose)'),
    Column('pos_y_enu_m', 'm', 'ENU', 'CG position north of the launch point (odom pose)'),
    Column('pos_z_enu_m', 'm', 'ENU', 'CG height above its launch position (odom pose)'),
    Column('quat_x_enu_flu', '1', 'ENU<-FLU', 'attitude quaternion x (odom pose, ROS order)'),
    Column('quat_y_enu_flu', '1', 'ENU<-FLU', 'attitude quaternion y'),
    Column('quat_z_enu_flu', '1', 'ENU<-FLU', 'attitude quaternion z'),
    Column('quat_w_enu_flu', '1', 'ENU<-FLU', 'attitude quaternion w'),
    Column('vel_x_flu_m_s', 'm/s', 'FLU', 'CG velocity wrt the ground (Earth frame; not the air in wind), body x (odom twist)'),
    Column('vel_y_flu_m_s', 'm/s', 'FLU', 'CG velocity, body y (left)'),
    Column('vel_z_flu_m_s', 'm/s', 'FLU', 'CG velocity, body z (up)'),
    Column('omega_x_flu_rad_s', 'rad/s', 'FLU', 'angular velocity wrt the ground (Earth frame; the gyro adds the Earth rate), body x (odom twist)'),
    Column('omega_y_flu_rad_s', 'rad/s', 'FLU', 'angular velocity wrt the ground, body y'),
    Column('omega_z_flu_rad_s', 'rad/s', 'FLU', 'angular velocity wrt the ground, body z'),
    # the same state in core frames
    Column('north_ned_m', 'm', 'NED', 'CG position north of the launch point'),
    Column('east_ned_m', 'm', 'NED', 'CG position east of the launch point'),
    Column('down_ned_m', 'm', 'NED', 'CG position below its launch position'),
    Column('roll_ned_frd_deg', 'deg', 'NED->FRD 3-2-1', 'roll angle'),
    Column('pitch_ned_frd_deg', 'deg', 'NED->FRD 3-2-1', 'pitch angle'),
    Column('yaw_ned_frd_deg', 'deg', 'NED->FRD 3-2-1', 'yaw angle'),
    Column('u_frd_m_s', 'm/s', 'FRD', 'CG velocity, body x'),
    Column('v_frd_m_s', 'm/s', 'FRD', 'CG velocity, body y (right)'),
    Column('w_frd_m_s', 'm/s', 'FRD', 'CG velocity, body z (down)'),
    Column('p_frd_rad_s', 'rad/s', 'FRD', 'roll rate'),
    Column('q_frd_rad_s', 'rad/s', 'FRD', 'pitch rate'),
    Column('r_frd_rad_s', 'rad/s', 'FRD', 'yaw rate'),
    # imu (same stamp)
    Column('accel_x_imu_m_s2', 'm/s^2', 'IMU (FLU)', 'specific force, REP 145 (imu linear_acceleration; the latest sample at or before t_s, stamped imu_t_s)'),
    Column('accel_y_imu_m_s2', 'm/s^2', 'IMU (FLU)', 'specific force y'),
    Column('accel_z_imu_m_s2', 'm/s^2', 'IMU (FLU)', 'specific force z'),
    Column('gyro_x_imu_rad_s', 'rad/s', 'IMU (FLU)', 'angular rate x (imu angular_velocity)'),
    Column('gyro_y_imu_rad_s', 'rad/s', 'IMU (FLU)', 'angular rate y'),
    Column('gyro_z_imu_rad_s', 'rad/s', 'IMU (FLU)', 'angular rate z'),
    # atmosphere and air data
    Column('static_pressure_pa', 'Pa', '', 'ambient static pressure (air/static_pressure, the latest sample at or before t_s: at air_data_t_s)'),
    Column('temperature_degc', 'degC', '', 'ambient temperature (air/temperature, at air_data_t_s)'),
    Column('dynamic_pressure_pa', 'Pa', '', 'dynamic pressure (air/dynamic_pressure, at air_data_t_s)'),
    Column('density_kg_m3', 'kg/m^3', '', 'ambient density (air/density, the latest value before odom: of air_data_t_s)'),
    Column('speed_of_sound_m_s', 'm/s', '', 'speed of sound (air/speed_of_sound, latest before odom)'),
    Column('mach_1', '1', '', 'Mach number (air/mach, latest before odom)'),
    Column('alpha_total_rad', 'rad', 'FRD', 'total angle of attack (air/alpha_total, latest before odom)'),
    Column('phi_aero_rad', 'rad', 'FRD', 'aerodynamic roll angle (air/phi_aero, latest before odom)'),
    # which samples the row holds (each stream at its own rate)
    Column('imu_t_s', 's', '', 'stamp of the imu sample in the row (= t_s when the imu runs at the odom rate or faster)'),
    Column('air_data_t_s', 's', '', 'stamp of the air/* samples in the row: the latest air-data instant at or before t_s (= t_s when fresh)'),
)

COLUMN_NAMES: tuple[str, ...] = tuple(c.name for c in COLUMNS)
_INDEX = {name: i for i, name in enumerate(COLUMN_NAMES)}


def _cell(value: float | None) -> str:
    # repr is the shortest string that round-trips the double exactly.
    return '' if value is None else repr(float(value))


class CsvWriter:
    """Append rows to a new CSV file; ``flush()`` makes them durable, whole lines only.

    Parameters
    ----------
    path : Path
        File to create; it must not exist (``FileExistsError`` otherwise).

    Notes
    -----
    Rows wait in memory until :meth:`flush`, which writes them (all, or the first ``rows`` of
    them) in one ``os.write`` of whole lines and fsyncs. A write the disk cuts short (ENOSPC,
    EIO) is undone: the file is truncated back to its last complete line, so it never ends in a
    partial row, and the ``OSError`` is raised; the rows not written stay queued.
    """

    def __init__(self, path: Path) -> None:
        self.path = Path(path)
        self._fd = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
        self._header = (','.join(COLUMN_NAMES) + '\n').encode('ascii')
        self._pending: list[bytes] = []
        self._size = 0              # bytes of complete lines in the file
        self.rows_written = 0       # rows given to write_row
        self.rows_durable = 0       # rows in the file, fsync'd
        self._closed = False

    def write_row(self, row: Sequence[float | None]) -> None:
        """Queue one row (values in ``COLUMN_NAMES`` order; None for a missing value)."""
        if len(row) != len(COLUMN_NAMES):
            raise ValueError(f'row has {len(row)} values, the CSV has {len(COLUMN_NAMES)} columns')
        self._pending.append((','.join(map(_cell, row)) + '\n').encode('ascii'))
        self.rows_written += 1

    @property
    def rows_pending(self) -> int:
        """Rows queued and not yet in the file."""
        return len(self._pending)

    def flush(self, rows: int | None = None) -> None:
        """Write the first ``rows`` queued rows (default all) in one system call, then fsync.

        Raises
        ------
        OSError
            When the write or the fsync fails; the file is then back at its last complete line.
        """
        if self._closed:
            return
        count = len(self._pending) if rows is None else max(0, min(rows, len(self._pending)))
        head = self._header if self._size == 0 else b''
        data = head + b''.join(self._pending[:count])
        if data:
            view = memoryview(data)
            try:
                while view:
                    view = view[os.write(self._fd, view):]
                os.fsync(self._fd)
            except OSError:
                self._undo()
                raise
            self._size += len(data)
            del self._pending[:count]
            self.rows_durable += count
        else:
            os.fsync(self._fd)

    def _undo(self) -> None:
        """Cut the file back to its last complete line (what a failed write added goes)."""
        try:
            os.ftruncate(self._fd, self._size)
            os.lseek(self._fd, self._size, os.SEEK_SET)
            os.fsync(self._fd)
        except OSError:
            pass

    def discard(self) -> int:
        """Drop the queued rows (they will never be written); returns how many."""
        dropped = len(self._pending)
        self._pending.clear()
        return dropped

    def close(self, flush: bool = True) -> None:
        """Flush (unless ``flush`` is false) and close; idempotent. The file is closed even
        when the flush fails (its ``OSError`` is raised)."""
        if self._closed:
            return
        try:
            if flush:
                self.flush()
        finally:
            self._closed = True
            os.close(self._fd)


class PartialLineError(ValueError):
    """A recorder CSV ends in a line without its newline (a write cut short)."""


def read_csv(path: Path, partial_tail: str = 'error') -> dict[str, list[float]]:
    """Columns of a recorder CSV as lists of floats (NaN for empty cells).

    Every line must be complete: a last line without its newline (a write cut short, which the
    recorder's writer never leaves but a copy or another tool might) raises
    :class:`PartialLineError` naming it, unless ``partial_tail='drop'``, which drops it with a
    ``RuntimeWarning`` saying so. Any other malformed line raises ``ValueError`` naming its
    number.
    """
    if partial_tail not in ('error', 'drop'):
        raise ValueError(f"partial_tail must be 'error' or 'drop', got {partial_tail!r}")
    text = Path(path).read_text('ascii')
    lines = text.split('\n')
    if not lines or not lines[0]:
        raise ValueError(f'{path}: no header line')
    header = lines[0].split(',')
    columns: dict[str, list[float]] = {name: [] for name in header}
    # split() leaves '' after the final newline; anything else there is a line without one.
    tail = lines[-1]
    body = lines[1:-1]
    if tail:
        where = f'{path} line {len(lines)}: incomplete last line ({len(tail)} bytes, no newline)'
        if partial_tail == 'error':
            raise PartialLineError(f"{where}; read it with partial_tail='drop' to skip it, or "
                                   'rebuild the CSV from the bag (summarize)')
        warnings.warn(f'{where}: dropped', RuntimeWarning, stacklevel=2)
    for number, line in enumerate(body, start=2):
        cells = line.split(',')
        if len(cells) != len(header):
            raise ValueError(f'{path} line {number}: {len(cells)} cells, header has {len(header)}')
        try:
            values = [float(c) if c else math.nan for c in cells]
        except ValueError as exc:
            raise ValueError(f'{path} line {number}: {exc}') from None
        for name, value in zip(header, values):
            columns[name].append(value)
    return columns


def plot_columns(columns: Mapping[str, Sequence[float]],
                 altitude_m: Sequence[float] | None = None) -> dict[str, list[float]]:
    """The keys ``aerobee_sim.results.plots.plot_flight`` takes, from recorder CSV columns.

    ``east_m`` / ``north_m`` are ENU x / y of odom (``east_ned_m`` / ``north_ned_m``),
    ``height_above_launch_m`` the CG height above its launch position (ENU z = -down_ned_m).
    ``altitude_m`` is the geodetic height (above the WGS84 ellipsoid) per row when given (the
    ``navsat/fix`` altitude at the rows' stamps, :func:`aerobee_sim.results.rebuild.fix_altitude_at`),
    else NaN: the CSV holds no geodetic height, and the plots then draw the height above launch,
    labelled so. Angles in degrees, rates FRD in rad/s.
    """
    n = len(columns['t_s'])
    if altitude_m is None:
        altitude = [math.nan] * n
    else:
        altitude = [float(a) for a in altitude_m]
        if len(altitude) != n:
            raise ValueError(f'altitude_m has {len(altitude)} values, the CSV {n} rows')
    return {
        't_s': list(columns['t_s']),
        'north_m': list(columns['north_ned_m']),
        'east_m': list(columns['east_ned_m']),
        'altitude_m': altitude,
        'height_above_launch_m': [-d for d in columns['down_ned_m']],
        'dynamic_pressure_pa': list(columns['dynamic_pressure_pa']),
        'mach': list(columns['mach_1']),
        'roll_deg': list(columns['roll_ned_frd_deg']),
        'pitch_deg': list(columns['pitch_ned_frd_deg']),
        'yaw_deg': list(columns['yaw_ned_frd_deg']),
        'p_rad_s': list(columns['p_frd_rad_s']),
        'q_rad_s': list(columns['q_frd_rad_s']),
        'r_rad_s': list(columns['r_frd_rad_s']),
        'alpha_total_deg': [math.degrees(a) for a in columns['alpha_total_rad']],
    }


class FlightStats:
    """Running extremes of a flight from the CSV rows, in O(1) memory.

    Apogee is the largest sampled CG height above the launch position; the sampling error at the
    publish rate is tiny because the vertical speed is zero there: 0.5 g (dt/2)^2 = 0.12 mm at
    100 Hz. Impact range is the horizontal distance of the last sample from the launch point.
    """

    def __init__(self) -> None:
        self.samples = 0
        self.apogee_m = -math.inf
        self.t_apogee_s = math.nan
        self.max_mach = -math.inf
        self.t_max_mach_s = math.nan
        self.max_dynamic_pressure_pa = -math.inf
        self.t_max_dynamic_pressure_s = math.nan
        self.last: list[float | None] | None = None

    def update(self, row: Sequence[float | None]) -> None:
        """Account for one row (``COLUMN_NAMES`` order)."""
        self.samples += 1
        self.last = list(row)
        t_s = row[0]
        height = row[_INDEX['pos_z_enu_m']]
        if height is not None and height > self.apogee_m:
            self.apogee_m, self.t_apogee_s = height, t_s
        mach = row[_INDEX['mach_1']]
        if mach is not None and mach > self.max_mach:
            self.max_mach, self.t_max_mach_s = mach, t_s
        qbar = row[_INDEX['dynamic_pressure_pa']]
        if qbar is not None and qbar > self.max_dynamic_pressure_pa:
            self.max_dynamic_pressure_pa, self.t_max_dynamic_pressure_s = qbar, t_s

    def impact_range_m(self) -> float | None:
        """Horizontal distance of the last sample from the launch point (None before any sample)."""
        if self.last is None:
            return None
        return math.hypot(self.last[_INDEX['north_ned_m']], self.last[_INDEX['east_ned_m']])

    def as_dict(self) -> dict:
        """JSON-ready figures (None where no sample carried the value)."""
        def finite(x: float) -> float | None:
            return x if math.isfinite(x) else None
        return {
            'samples': self.samples,
            'apogee_m': finite(self.apogee_m),
            't_apogee_s': finite(self.t_apogee_s),
            'max_mach': finite(self.max_mach),
            't_max_mach_s': finite(self.t_max_mach_s),
            'max_dynamic_pressure_pa': finite(self.max_dynamic_pressure_pa),
            't_max_dynamic_pressure_s': finite(self.t_max_dynamic_pressure_s),
            'impact_range_m': self.impact_range_m(),
            'last_t_s': None if self.last is None else self.last[0],
        }


def row_as_dict(row: Sequence[float | None]) -> dict[str, float | None]:
    """A row keyed by column name (for the event states in summary.json)."""
    return dict(zip(COLUMN_NAMES, row))
