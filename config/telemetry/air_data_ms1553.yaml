# Telemetry map of an air-data computer on a MIL-STD-1553 bus: which Chapter 10 channel and
# 1553 message carry which air-data quantity, and how its data word is encoded. Same keys as
# air_data_arinc429.yaml (docs/TELEMETRY.md describes every key); the bundled flight
# test/data/ch10/climb.c10 is recorded this way.
#
# The message: remote terminal 5 transmits subaddress 2 to the bus controller, four data
# words (command word 0x2C44, then the RT's status word, then the data words), recorded on
# Chapter 10 channel 5 (MIL-STD-1553 format 1, data type 0x19); all four quantities have the
# message's time (its intra-packet time stamp).
#
#   word  quantity                         encoding          LSB           range
#   1     Mach                             unsigned          2**-14        0 .. 3.99994
#   2     pressure altitude (1013.25 hPa)  two's complement  4 ft          +-131 068 ft
#   3     static air temperature           two's complement  0.125 degC    +-4 096 degC
#   4     static pressure                  unsigned          0.02 hPa      0 .. 1 310.7 hPa
#
# A 1553 data word has no SSM; its bus parity bit is checked by the recorder's bus monitor,
# which reports errors in the message's block status word, not in the recorded words.
format: flutter_ros telemetry map 1

# Time: as in air_data_arinc429.yaml (time packets on channel 1, 10 MHz counter).
time:
  channel_id: 1
  max_gap_s: 1.5
  jump_tolerance_s: 0.001

# One air-data step per Mach word; the other quantities arrive in the same message, so
# they are never older than it.
step_quantity: mach
max_age_s: 0.25

quantities:
  mach:                        # data word 1
    source: ms1553
    channel_id: 5
    rt: 5
    subaddress: 2
    transmit: true
    word: 1
    encoding: unsigned
    lsb: 0.00006103515625      # 2**-14
    unit: "1"
    valid: [0.0, 4.0]
  pressure_altitude:           # data word 2
    source: ms1553
    channel_id: 5
    rt: 5
    subaddress: 2
    transmit: true
    word: 2
    encoding: twos_complement
    lsb: 4.0
    unit: ft
    valid: [-2000.0, 100000.0]
  static_air_temperature:      # data word 3
    source: ms1553
    channel_id: 5
    rt: 5
    subaddress: 2
    transmit: true
    word: 3
    encoding: twos_complement
    lsb: 0.125
    unit: degC
    valid: [-99.0, 150.0]
  static_pressure:             # data word 4
    source: ms1553
    channel_id: 5
    rt: 5
    subaddress: 2
    transmit: true
    word: 4
    encoding: unsigned
    lsb: 0.02
    unit: hPa
    valid: [3.0, 1350.0]       # about 0.1 .. 40 inHg, the ARINC map's range
