# The flutter monitor's answer to one air-data sample, typed and stamped: one message per
# answer of the flutter_ros monitor on its topic flutter/status (docs/ROS.md, "The
# FlutterMargin message"). A value the monitor does not stand behind is NaN (or -1 for
# critical_mode), never a number; the same trusted values go out on flutter/margin,
# flutter/speed and flutter/frequency.

# stamp: the receipt time of the Mach value this answers, on the monitor's clock (the bag
# time of the Mach sample on a replay), exactly, to the nanosecond; for an answer that no
# sample closed (STALE from the watchdog, a stalled clock) the time it was made.
# frame_id: the fully qualified name of the monitor that answered, e.g. /left/monitor.
std_msgs/Header header

# Diagnostic level of the answer, as diagnostic_msgs/DiagnosticStatus and the monitor's
# "<node>: flutter margin" status on /diagnostics.
uint8 OK=0
uint8 WARN=1
uint8 ERROR=2
uint8 STALE=3
uint8 level

# True when margin, the flutter values and divergence_speed are values the monitor stands
# behind (OK, WARN, or ERROR on the margin or the damping); false: every one of them NaN.
bool trusted

# Number of the complete sample answered (the count of complete samples so far; a STALE
# answer carries the number of the last complete sample).
uint32 sample

# [1] Flutter margin V_f / V - 1 at the sample's Mach number and density (V: true airspeed),
# or the lower bound below.
float64 margin

# True when no flutter lies in the searched speed range: margin is then that of the top of
# the range (a lower bound), and flutter_speed, flutter_frequency are NaN.
bool margin_is_lower_bound

# [m/s] true airspeed of the p-k flutter point at the sample's Mach number and density.
float64 flutter_speed

# [Hz] frequency of the flutter point.
float64 flutter_frequency

# Index of the mode that flutters (0-based, in-vacuo mode order of the table: increasing
# frequency); -1 when there is none or it is not trusted.
int32 critical_mode

# [m/s] lowest static divergence speed in the searched range; NaN when there is none.
float64 divergence_speed

# [1] Mach number of the sample answered; NaN when the answer judged no sample (STALE).
float64 mach

# [kg/m^3] air density of the sample answered; NaN when the answer judged no sample.
float64 density

# [m/s] true airspeed V = M a(h) of the sample (a: 1976 standard atmosphere at the
# geometric altitude h); NaN when not computed.
float64 true_airspeed

# Content hash (sha256, hex) of the Q table that answered; empty when no table is in use.
string table_hash
