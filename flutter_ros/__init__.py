"""flutter_ros — ROS 2 nodes around solver_core: table precompute, live flutter monitor,
bag replay. Nodes are thin adapters; every number they publish comes from solver_core."""
