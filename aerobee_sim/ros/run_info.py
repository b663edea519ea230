"""sim_node's ``run_info`` publisher: the run description (aerobee_sim.results.run_info), latched.

Published at start-up and again after every parameter change (a rebuilt scenario, a new rate),
so the latest message always describes what the node is doing; a recorder subscribes transient
local and receives it whenever it starts.
"""
from __future__ import annotations

from typing import Any

from std_msgs.msg import String

from aerobee_sim.results.run_info import describe_run, encode_run_info
from aerobee_sim.interface import topics
from aerobee_sim.ros.qos import publisher_qos

__all__ = ['RunInfoPublisher']


class RunInfoPublisher:
    """The latched ``run_info`` publisher of one node."""

    def __init__(self, node: Any) -> None:
        self._node = node
        self._pub = node.create_publisher(String, topics.RUN_INFO_TOPIC,
                                          publisher_qos(topics.RUN_INFO_SPEC.qos))
        self.published = 0
        #: The description last published (a dict, module aerobee_sim.results.run_info).
        self.info: dict | None = None

    def publish(self, settings: Any, scenario: Any) -> None:
        """Publish the description of the node's parameters as ``ros2 param get`` shows them
        (the scenario-override ones at their resolved values), ``settings`` (params.Settings:
        scenario path, overrides) and ``scenario`` (the core Scenario flown)."""
        node = self._node
        values = {name: p.value for name, p in node.get_parameters_by_prefix('').items()}
        self.info = describe_run(values, scenario, settings.scenario_path, settings.overrides,
                                 node.get_namespace(), node.get_fully_qualified_name())
        self._pub.publish(String(data=encode_run_info(self.info)))
        self.published += 1
