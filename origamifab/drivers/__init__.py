"""Devices: protocol encoders and streamers (HPGL, GPGL, GRBL), transports, simulated devices."""
