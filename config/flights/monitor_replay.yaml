# Overrides for replaying recorded flights through the monitor (flutter-replay): bag time
# on /clock, reliable inputs with a deep queue (lockstep loses nothing).
/**/monitor:
  ros__parameters:
    use_sim_time: true
    input_qos: reliable
    input_depth: 1000
