# Parameters of the table precompute (ros2 run flutter_ros precompute --ros-args --params-file
# share/flutter_ros/config/precompute.yaml). Read-only after start; ranges checked.
# /**: whatever the node's name and namespace (announce_topic is relative: -r __ns:=/left
# announces on /left/flutter/table)
/**:
  ros__parameters:
    wing: config/wings/ha145_aluminium.yaml   # relative: working directory, then share/flutter_ros
    machs: [1.2, 1.3, 1.4, 1.5, 1.6, 1.8, 2.0, 2.2, 2.5, 2.8, 3.0]
    # k = omega b_ref / V; b_ref is 26 mm for this wing: k down to 0.002 reaches ~700 m/s
    # flutter, up to 1.5 keeps all ten modes inside the table at 300 m/s and up
    ks: [0.0, 0.002, 0.005, 0.01, 0.02, 0.03, 0.05, 0.08, 0.12, 0.2, 0.3, 0.45, 0.7, 1.0, 1.5]
    method: bem             # bem (the paper's method) | piston
    bem_formulation: direct # direct (closed-surface BEM, ~30 s for this grid on 2 cores) | mean-plane
    thickness: true
    n_modes: 10
    output: flutter_table.npz
    reuse: true             # reuse output made from the same wing, method and grid
    announce_topic: flutter/table
    hardware_id: ""         # of the /diagnostics statuses; empty: the node's name
    exit_when_done: false   # stay up serving the latched announcement
    workers: 0              # > 0: Mach rows on a local Dask cluster of that many processes
    scheduler: ""           # tcp://HOST:PORT: Mach rows on that existing Dask cluster
