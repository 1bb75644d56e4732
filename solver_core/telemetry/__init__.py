"""Flight-test telemetry in: IRIG 106 Chapter 10 recordings and UDP streams to air data and
accelerometer samples (no ROS).

    telemetry_map   the map file: which channel, bus word and encoding carries what
    units           the map's units to SI
    arinc429        ARINC 429 words: label, SDI, SSM, parity, BNR and BCD values
    ms1553          MIL-STD-1553 messages: command word, data words
    ch10_stream     Chapter 10 packets read with pychapter10, checked (sync, checksums, length)
    clock           absolute time from time packets and the relative time counter
    air_data        words -> Mach, pressure altitude, density steps (the map's step rule)
    accelerometers  analog samples -> m/s^2, low-pass filtered and decimated
    decoder         the above in one streaming decoder, with its counts (the summary)
    udp_transfer    the IRIG 106 UDP transfer format 1 (whole and segmented packets)
"""
