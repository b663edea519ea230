"""One rocket: sim_node, recorder_node, and on request autopilot_node and viz_node.

    ros2 launch aerobee_sim aerobee.launch.py --show-args               # the arguments
    ros2 launch aerobee_sim aerobee.launch.py                           # default scenario, real time
    ros2 launch aerobee_sim aerobee.launch.py real_time_factor:=0 output_dir:=/data/aerobee
    ros2 launch aerobee_sim aerobee.launch.py scenario:=aerobee150a_two_stage viz:=true
    ros2 launch aerobee_sim aerobee.launch.py scenario:=controlled_rate_hold autopilot:=true
    ros2 launch aerobee_sim aerobee.launch.py namespace:=rocket1 params_file:=my_sim_node.yaml

Thin: the arguments, their checks and what each node gets are aerobee_sim.interface.launch_args
(tested without launch). An unknown argument, a scenario or params file that does not exist, or
a bad value stops the launch before any node starts, naming the argument. With ``record`` the
launch ends when the recorder has written the run (at impact); a node that exits with an error
ends it too, with exit status 1, so the launch never waits on a node that is gone. Set
``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` and a ``ROS_DOMAIN_ID`` of your own beforehand to
keep DDS traffic on loopback.

Included from another launch file, this file sees that file's launch configurations too and
refuses them as unknown: include it in a ``GroupAction(..., forwarding=False,
launch_configurations={...})`` that passes only its own arguments.
"""
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction, Shutdown
from launch_ros.actions import Node

from aerobee_sim.interface import launch_args


def _on_exit(spec):
    def handler(event, context):
        problem = launch_args.exit_problem(spec, event.returncode)
        if problem is not None and not context.is_shutdown:
            raise RuntimeError(problem)     # launch logs it on one line and exits with status 1
        return [Shutdown(reason=f'{spec.fully_qualified_name} '
                         + ('finished the run' if spec.ends_run else 'exited'))]
    return handler


def _nodes(context):
    values = context.launch_configurations
    launch_args.check_known(values, launch_args.ARGUMENTS, 'aerobee.launch.py')
    options = launch_args.parse(values)
    return [Node(package=s.package, executable=s.executable, name=s.name, namespace=s.namespace,
                 parameters=list(s.parameters), ros_arguments=list(s.ros_arguments),
                 output='screen', on_exit=_on_exit(s))
            for s in launch_args.nodes(options)]


def generate_launch_description() -> LaunchDescription:
    return LaunchDescription(
        [DeclareLaunchArgument(a.name, default_value=a.default, description=a.description)
         for a in launch_args.ARGUMENTS]
        + [OpaqueFunction(function=_nodes)])
