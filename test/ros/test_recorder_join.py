"""RowJoiner without ROS: one row per odom, partners joined by stamp in either arrival order."""
import pytest

pytest.importorskip('rclpy')
from aerobee_sim.interface import topics  # noqa: E402
from aerobee_sim.interface.recorder_join import JOINED_LATEST, ROW_WAIT, RowJoiner  # noqa: E402
from aerobee_sim.results.recorder_csv import COLUMN_NAMES  # noqa: E402

POSE = ((1.0, 2.0, 3.0), (0.0, 0.0, 0.0, 1.0), (4.0, 0.0, 0.0), (0.1, 0.0, 0.0))
COL = {name: i for i, name in enumerate(COLUMN_NAMES)}


def _tick(joiner, stamp, mach, odom_first=False):
    partners = [(topics.IMU_TOPIC, (0.0, 0.0, 9.8, 0.1, 0.0, 0.0)),
                (topics.STATIC_PRESSURE_TOPIC, (1000.0 + stamp,)),
                (topics.TEMPERATURE_TOPIC, (15.0,)), (topics.DYNAMIC_PRESSURE_TOPIC, (5.0,))]
    for name in JOINED_LATEST:
        joiner.latest(name, mach if name == topics.MACH_TOPIC else 1.0)
    if odom_first:
        joiner.odom(stamp, *POSE)
    for name, values in partners:
        joiner.stamped(name, stamp, values)
    if not odom_first:
        joiner.odom(stamp, *POSE)


def test_rows_join_partners_of_the_same_stamp_whatever_the_order():
    rows = []
    joiner = RowJoiner(rows.append)
    _tick(joiner, 10, 0.5)
    _tick(joiner, 20, 0.6, odom_first=True)     # partners after their odom
    joiner.emit(everything=True)
    assert [r[COL['t_s']] for r in rows] == [10e-9, 20e-9]
    assert [r[COL['static_pressure_pa']] for r in rows] == [1010.0, 1020.0]
    assert [r[COL['mach_1']] for r in rows] == [0.5, 0.6]
    assert len(rows[0]) == len(COLUMN_NAMES)
    assert rows[0][COL['down_ned_m']] == -3.0          # ENU z up = NED down, negated
    assert sum(joiner.join_mismatch.values()) == 0


def test_a_missing_partner_is_given_up_after_row_wait_rows_and_counted():
    rows = []
    joiner = RowJoiner(rows.append)
    joiner.odom(5, *POSE)                               # no partner ever arrives for stamp 5
    for k in range(1, ROW_WAIT + 2):
        _tick(joiner, 5 + 10 * k, 0.5)
    assert rows and rows[0][COL['t_s']] == 5e-9
    assert rows[0][COL['static_pressure_pa']] is None
    assert joiner.join_mismatch[topics.IMU_TOPIC] == 1
    assert joiner.join_mismatch[topics.MACH_TOPIC] == 1   # no fresh Float64 before it either


def _air(joiner, stamp, q, rho=1.2, floats_first=True):
    """One air-data instant: pressures stamped ``stamp``, dynamic pressure ``q``, density."""
    if floats_first:
        for name in JOINED_LATEST:
            joiner.latest(name, rho if name == topics.DENSITY_TOPIC else 0.5)
    for name, values in ((topics.STATIC_PRESSURE_TOPIC, (1000.0 + stamp,)),
                         (topics.TEMPERATURE_TOPIC, (15.0,)),
                         (topics.DYNAMIC_PRESSURE_TOPIC, (q,))):
        joiner.stamped(name, stamp, values)


def test_slower_air_data_rows_hold_the_latest_sample_at_or_before_their_stamp():
    # odom and imu every 10 ns, air data every 100 ns (a 10 Hz air stream beside 100 Hz odom):
    # each row holds the air sample of the latest air instant at or before it, and says which.
    rows = []
    joiner = RowJoiner(rows.append)
    for k in range(25):
        stamp = 10 * k
        if stamp % 100 == 0:
            _air(joiner, stamp, q=float(stamp))
        joiner.stamped(topics.IMU_TOPIC, stamp, (0.0, 0.0, 9.8, 0.0, 0.0, 0.0))
        joiner.odom(stamp, *POSE)
    # the row at 240 still waits: air data at or after it not seen yet
    assert len(rows) == 21
    _air(joiner, 300, q=300.0)
    joiner.emit(everything=True)
    assert len(rows) == 25
    for row in rows:
        t_ns = round(row[COL['t_s']] * 1e9)
        air_ns = t_ns - t_ns % 100
        assert row[COL['air_data_t_s']] == air_ns / 1e9          # NS_PER_S
        assert row[COL['dynamic_pressure_pa']] == float(air_ns)
        assert row[COL['static_pressure_pa']] == 1000.0 + air_ns
        assert row[COL['density_kg_m3']] == 1.2
        assert row[COL['imu_t_s']] == row[COL['t_s']]
    assert sum(joiner.join_mismatch.values()) == 0


def test_a_float_still_in_flight_at_a_fresh_air_row_is_left_empty_and_counted():
    rows = []
    joiner = RowJoiner(rows.append)
    joiner.stamped(topics.IMU_TOPIC, 0, (0.0,) * 6)
    _air(joiner, 0, q=1.0)
    joiner.odom(0, *POSE)
    joiner.stamped(topics.IMU_TOPIC, 10, (0.0,) * 6)
    _air(joiner, 10, q=2.0, floats_first=False)     # the Float64 values come after the odom
    joiner.odom(10, *POSE)
    joiner.emit(everything=True)
    assert rows[1][COL['dynamic_pressure_pa']] == 2.0
    assert rows[1][COL['density_kg_m3']] is None       # not the previous instant's value
    assert joiner.join_mismatch[topics.DENSITY_TOPIC] == 1
