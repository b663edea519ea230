"""What the aerobee_sim nodes promise the ROS graph, as plain Python: topic and service names,
parameter tables and their checks, launch arguments, pacing and clock rules, command checks, the
robot description's geometry, the health behind ``/diagnostics``, and the one place where core
frames (NED / FRD) become ROS frames (ENU / FLU, ``conversions``).

Nothing here imports rclpy or a message package, so every rule is tested without DDS and used by
the headless tools (the recorder's joins, ``summarize``) as well as by the nodes in
``aerobee_sim.ros``, which only wire these to rclpy.
"""
