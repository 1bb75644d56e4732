# Parameters of the flutter monitor (ros2 run flutter_ros monitor --ros-args --params-file
# share/flutter_ros/config/monitor.yaml). Units in brackets; ranges are checked at start.
# Every value but table_path is the node's built-in default (solver_core.defaults for
# the flutter settings; `flutter-core flutter` uses the same), so a node started without this
# file answers as one started with it; a test holds this file to the node's defaults.
# The key /** gives these to the node whatever its name (-r __node:=monitor_left) and
# namespace; topic names are relative, so -r __ns:=/left alone moves every topic to /left/...
/**:
  ros__parameters:
    # Q table (.npz). Relative: the working directory, then share/flutter_ros. The bundled
    # table is the demo wing (15° swept aluminium plate wing of the paper, Mach 1.2-3.0): give
    # your own wing's table here. Empty: wait for an announcement on table_topic.
    table_path: data/tables/ha145_aluminium_bem.npz
    table_topic: flutter/table     # latched std_msgs/String JSON from the precompute node
    mach_topic: air_data/mach
    density_topic: air_data/density      # [kg/m^3]
    altitude_topic: air_data/altitude    # [m], geometric, for the standard-atmosphere speed of sound
    air_data_topic: air_data/sample      # flutter_ros_msgs/AirData: Mach, density, altitude in one stamped message
    input_qos: sensor_data         # sensor_data (best effort, depth 5) | reliable
    input_depth: 100               # [messages] queue depth of reliable inputs
    margin_topic: flutter/margin
    frequency_topic: flutter/frequency   # [Hz]
    speed_topic: flutter/speed           # [m/s] true airspeed
    status_topic: flutter/status         # flutter_ros_msgs/FlutterMargin, one per answer
    hardware_id: ""                # of the /diagnostics statuses; empty: the node's name
    warn_margin: 0.15              # [1] WARN below this margin (CS 25.629 / MIL-A-8870C: 15 %)
    min_damping: 0.03              # [1] WARN when the lowest modal damping g is below this
    stale_timeout: 0.5             # [s] an input older than this is STALE
    matched_point: true            # matched-point margin at constant altitude
    flutter_method: pk             # pk | k
    structural_damping: 0.03       # [1] structural damping g assumed on every mode (typical
                                   #     of metal wings; replace with ground-test values)
    speed_min: 100.0               # [m/s] flutter search range (0 and 0: the solver's range
    speed_max: 2000.0              # [m/s]   from the table's k range, which may stop short);
                                   #     no flutter below speed_max: the margin is a lower bound
    clock_timeout: 2.0             # [s] wall clock: with use_sim_time, STALE "clock stalled"
                                   #     after the node clock stood still this long
    expected_wing_hash: ""         # pin: wing_hash tables must be made from; empty: any
                                   #     (accepted_table_hashes: [hash, ...] pins the tables too)
    diagnostics_period: 1.0        # [s] margin status on /diagnostics this often (node clock) and
                                   #     at once on a change of level or table; 0: every answer
                                   #     (the per-sample answer is flutter/status, FlutterMargin)
    executor: fast_path            # fast_path: inputs on their own wait set, other callbacks on a
                                   #     second thread | single_threaded | events (one rclpy
                                   #     executor for all; events: rclpy.experimental.EventsExecutor)
    gc_freeze: true                # gc.freeze() after start-up: no collection walks the start-up heap
    cpu_affinity: ""               # CPUs of every monitor thread (e.g. "1", "0,2-3"); empty: any
    realtime_priority: 0           # SCHED_FIFO priority 1-99 of every monitor thread where
                                   #     permitted (CAP_SYS_NICE / RLIMIT_RTPRIO); 0: off
