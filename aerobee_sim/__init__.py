"""aerobee_sim: real-time nonlinear 6-DOF simulation of the Aerobee 150A for ROS 2.

The physics core (environment, vehicle, dynamics, simulation) imports no rclpy; the ROS 2 nodes in
``aerobee_sim.ros`` are thin adapters around it and the rclpy-free ``aerobee_sim.interface``.
"""
__version__ = '0.1.0'
