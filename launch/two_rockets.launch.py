"""Two rockets in one graph: /rocket1 and /rocket2, each with its sim_node and its recorder.

    ros2 launch aerobee_sim two_rockets.launch.py real_time_factor:=0 output_dir:=/tmp/pair
    ros2 launch aerobee_sim two_rockets.launch.py scenario2:=aerobee150a_two_stage viz:=true

Each rocket's topics, services and frame ids follow its namespace (sim_node's and viz_node's
frame_prefix 'auto': rocket1/odom, rocket1/base_link, ...); only rocket1's sim_node publishes
/clock (two sources would make sim time jump back and forth); each recorder records its own
rocket (output_dir/rocket1/run_*, output_dir/rocket2/run_*) and paces its own sim_node. The
launch ends once both recorders have written their run, or as soon as any node fails (exit
status 1). Arguments and their checks: aerobee_sim.interface.launch_args (``TWO_ROCKET_ARGUMENTS``).
"""
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction, Shutdown
from launch_ros.actions import Node

from aerobee_sim.interface import launch_args


def _on_exit(spec, finished, to_finish):
    def handler(event, context):
        problem = launch_args.exit_problem(spec, event.returncode)
        if problem is not None and not context.is_shutdown:
            raise RuntimeError(problem)     # launch logs it on one line and exits with status 1
        if not spec.ends_run:
            return [Shutdown(reason=f'{spec.fully_qualified_name} exited')]
        finished.add(spec.fully_qualified_name)
        if finished >= to_finish:
            return [Shutdown(reason='both recorders finished their run')]
        return None
    return handler


def _nodes(context):
    values = context.launch_configurations
    launch_args.check_known(values, launch_args.TWO_ROCKET_ARGUMENTS, 'two_rockets.launch.py')
    specs = [s for options in launch_args.parse_two_rockets(values)
             for s in launch_args.nodes(options)]
    to_finish = {s.fully_qualified_name for s in specs if s.ends_run}
    finished = set()
    return [Node(package=s.package, executable=s.executable, name=s.name, namespace=s.namespace,
                 parameters=list(s.parameters), ros_arguments=list(s.ros_arguments),
                 output='screen', on_exit=_on_exit(s, finished, to_finish))
            for s in specs]


def generate_launch_description() -> LaunchDescription:
    return LaunchDescription(
        [DeclareLaunchArgument(a.name, default_value=a.default, description=a.description)
         for a in launch_args.TWO_ROCKET_ARGUMENTS]
        + [OpaqueFunction(function=_nodes)])
