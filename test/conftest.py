"""Shared pytest set-up.

DDS network rule: every process that starts rclpy runs with discovery on loopback and a domain id
of its own. Setting the variables here, at import time, happens before any test imports rclpy, and
subprocesses started by tests inherit them. Under pytest-xdist (``-n 2``) each worker process
takes the next domain id after the caller's (worker gw0 the caller's own, gw1 the one after), so
two workers' nodes never see each other.
"""
import os

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.setdefault('ROS_DOMAIN_ID', str(1 + os.getpid() % 100))
_WORKER = os.environ.get('PYTEST_XDIST_WORKER', '')
if _WORKER.startswith('gw'):
    # 0..101: the domain ids whose DDS ports stay below Linux's ephemeral port range
    os.environ['ROS_DOMAIN_ID'] = str((int(os.environ['ROS_DOMAIN_ID']) + int(_WORKER[2:])) % 102)


import pytest  # noqa: E402 - after the DDS variables, on purpose


@pytest.fixture(scope='module')
def sim_node_defaults():
    """sim_node's default settings, their scenario and the values as the node shows them (the
    parameters "from the scenario" resolved)."""
    from aerobee_sim.interface import params
    settings = params.validate({})
    scenario = params.build_scenario(settings)
    shown = dict(settings.values)
    shown.update(dict(params.resolved_updates(scenario, params.from_scenario_names(settings))))
    return settings, scenario, shown
