"""sim_node flies the real two-stage scenario as it flies the others (the `scenario` parameter):
the booster's separation and impact come out on `events`, NavSatFix follows the flight on the
round rotating Earth, and the node's event times agree with the headless runner's."""
import json

import pytest

from sensor_msgs.msg import NavSatFix
from std_msgs.msg import String

from aerobee_sim.paths import config_dir
from aerobee_sim.interface import topics
from aerobee_sim.ros import qos

pytestmark = [pytest.mark.ros, pytest.mark.slow]

SCENARIO = config_dir() / 'scenarios' / 'aerobee150a_two_stage.yaml'


def test_sim_node_two_stage_separates_and_reports_both_impacts(harness, real_factory):
    from aerobee_sim.config import load_scenario
    from aerobee_sim.simulation.batch import run_flight

    node = harness.sim_node(real_factory, scenario=str(SCENARIO), real_time_factor=0.0)
    events = harness.collect(topics.EVENTS_TOPIC, String, qos.subscriber_qos('events'))
    fixes = harness.collect(topics.NAVSAT_TOPIC, NavSatFix, qos.subscriber_qos('sensor', 10000))
    assert harness.spin_until(lambda: node.streams.pub_events.get_subscription_count() > 0
                              and node.streams.pub_navsat.get_subscription_count() > 0)

    def seen(name):
        return next((json.loads(m.data) for m in events
                     if json.loads(m.data).get(topics.EVENT_KEY_EVENT) == name), None)
    # the booster lands at about 33 s of flight: a few seconds of wall time at full speed
    assert harness.spin_until(lambda: seen('booster_impact') is not None, 120.0), \
        [json.loads(m.data)[topics.EVENT_KEY_EVENT] for m in events]
    node.paused = True
    # the node's timer and the probe share one executor: drain what the probe has queued
    harness.spin_for(2.0)
    sep, impact = seen('booster_separation'), seen('booster_impact')
    headless = run_flight(load_scenario(SCENARIO), record_dt_s=0.01)
    by = headless.events_by_name
    # fixed-step RK4 in the node against the adaptive runner: same events, same times
    assert sep[topics.EVENT_KEY_T_S] == pytest.approx(by['booster_separation'].t_s, abs=1e-6)
    assert impact[topics.EVENT_KEY_T_S] == pytest.approx(by['booster_impact'].t_s, abs=0.05)
    # NavSatFix: geodetic, the headless flight's position at each fix's stamp (on a loaded
    # machine the probe, which shares the node's executor, may miss some: each one it got
    # must be right, and they must reach past the separation)
    site = load_scenario(SCENARIO).launch
    assert fixes[0].latitude == pytest.approx(site.latitude_deg, abs=1e-6)
    late = [f for f in fixes if f.header.stamp.sec + 1e-9 * f.header.stamp.nanosec > 3.0]
    assert late, 'no fix after the booster separation'
    for fix in fixes[::10] + late[-1:]:
        t = fix.header.stamp.sec + 1e-9 * fix.header.stamp.nanosec
        assert fix.altitude == pytest.approx(headless.at(t, 'altitude_m'), abs=0.5), t
        assert fix.latitude == pytest.approx(headless.at(t, 'latitude_deg'), abs=1e-6), t
        assert fix.longitude == pytest.approx(headless.at(t, 'longitude_deg'), abs=1e-6), t
    assert all(f.header.frame_id == 'base_link' for f in fixes[:10])
