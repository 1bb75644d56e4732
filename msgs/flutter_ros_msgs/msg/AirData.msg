# One air-data sample for the flutter_ros monitor, the three values together (docs/ROS.md,
# "The stamped air-data input"): what an air-data computer or a Chapter 10 telemetry bridge
# measured at one instant. One message is one complete sample: the monitor answers it at
# once, with no pairing of separate topics (and no sample closed incomplete because one
# topic overtook another on the way).

# stamp: when the values were measured (the source's clock); frame_id: the source, e.g.
# adc_left. The monitor judges ages and stamps its answer by the receipt time on its own
# clock, as for the three Float64 topics, so that both inputs answer alike.
std_msgs/Header header

# [1] Mach number.
float64 mach

# [kg/m^3] air density.
float64 density

# [m] geometric altitude (for the 1976 standard-atmosphere speed of sound).
float64 altitude
