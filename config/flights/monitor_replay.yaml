# Overrides for replaying recorded flights through the monitor (flutter-replay; the
# bundled flights and golden bags, python -m flutter_ros.make_flights --golden):
# bag time on /clock, reliable inputs with a deep queue (lockstep loses nothing), and a
# staleness timeout that is not a multiple of the flights' 0.1 s sample period, so that no
# sample's age sits on the boundary (ages are whole ns; exactly the timeout is not stale).
/**:
  ros__parameters:
    use_sim_time: true
    input_qos: reliable
    input_depth: 1000
    stale_timeout: 0.35
