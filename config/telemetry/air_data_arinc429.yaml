# Telemetry map: which Chapter 10 channel carries which air-data quantity, and how its
# words are encoded. Read by `flutter-core ch10-to-bag --map` and the ch10_bridge node
# (parameter map_path); docs/TELEMETRY.md describes every key.
#
# The air-data computer's ARINC 429 words, labels of ARINC Characteristic 706 (the Mark 5
# air data system), all BNR (two's complement, sign in bit 29, data from bit 28 down):
#
#   label  quantity                        range           sig. bits  resolution (LSB)
#   203    pressure altitude (1013.25 hPa)  +-131 072 ft    17         1 ft
#   205    Mach                             4.096           16         0.000 062 5
#   213    static air temperature           +-512 degC      11         0.25 degC
#   217    static pressure (corrected)      64 inHg         16         0.000 976 6 inHg
#
# LSB = range / 2**significant_bits (the "range" of a BNR label is the value of the sign
# bit's weight). SSM of BNR words: 00 failure warning, 01 no computed data, 10 functional
# test, 11 normal operation: only normal operation gives a value.
format: flutter_ros telemetry map 1

# Time: every value's absolute time is the last time packet's time plus the relative time
# counter (10 MHz) elapsed since it. A time packet later than max_gap_s after the previous
# one is reported as a gap; one that disagrees with the counter by more than jump_tolerance_s
# as a jump.
time:
  channel_id: 1
  max_gap_s: 1.5
  jump_tolerance_s: 0.001

# One air-data step per word of this quantity, at that word's time; the other quantities
# enter the step with their newest valid value no older than max_age_s.
step_quantity: mach
max_age_s: 0.25

quantities:
  mach:
    source: arinc429
    channel_id: 3
    bus: 0
    label: "205"
    sdi: any
    encoding: bnr
    significant_bits: 16
    range: 4.096
    unit: "1"
    valid: [0.0, 4.0]
  pressure_altitude:
    source: arinc429
    channel_id: 3
    bus: 0
    label: "203"
    sdi: any
    encoding: bnr
    significant_bits: 17
    range: 131072.0
    unit: ft
    valid: [-2000.0, 100000.0]
  static_air_temperature:
    source: arinc429
    channel_id: 3
    bus: 0
    label: "213"
    sdi: any
    encoding: bnr
    significant_bits: 11
    range: 512.0
    unit: degC
    valid: [-99.0, 150.0]
  static_pressure:
    source: arinc429
    channel_id: 3
    bus: 0
    label: "217"
    sdi: any
    encoding: bnr
    significant_bits: 16
    range: 64.0
    unit: inHg
    valid: [0.1, 40.0]

# Accelerometers: analog channels (packet type 0x21), 16-bit two's complement samples;
# acceleration = scale * count + offset (m/s^2). Published as sensor_msgs/Imu
# (linear_acceleration.z) on /flutter/accel/<name>, low-pass filtered and decimated from
# the recorded sample_rate_hz to publish_rate_hz (an integer divisor of it).
accelerometers:
  - {name: tip_front, channel_id: 16, subchannel: 1, sample_rate_hz: 2000.0, publish_rate_hz: 200.0, scale: 0.01, offset: 0.0}
  - {name: tip_rear, channel_id: 16, subchannel: 2, sample_rate_hz: 2000.0, publish_rate_hz: 200.0, scale: 0.01, offset: 0.0}
  - {name: mid_front, channel_id: 16, subchannel: 3, sample_rate_hz: 2000.0, publish_rate_hz: 200.0, scale: 0.01, offset: 0.0}
  - {name: mid_rear, channel_id: 16, subchannel: 4, sample_rate_hz: 2000.0, publish_rate_hz: 200.0, scale: 0.01, offset: 0.0}
