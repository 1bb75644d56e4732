"""solver_core — supersonic flutter of thin wings, without ROS.

The chain, one subpackage per link (see docs/NOTATION.md for symbols, axes and units):

    wing        wing definitions (YAML schema, planform, thickness distribution)
    structure   plate finite elements, natural modes, Nastran BDF import
    aero        supersonic boundary-element method and piston theory
    coupling    surface spline, downwash, generalized aerodynamic forces
    tables      Q(Mach, k) table files, interpolation, Nastran OUTPUT4 import
    flutter     K and p-k solvers, mode tracking, atmosphere, matched point

This package never imports rclpy: the ROS 2 nodes live in ``flutter_ros``.
"""

__version__ = "0.1.0"
