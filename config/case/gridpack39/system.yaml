# System data of GridPACK's public IEEE 39-bus case (the FIDVR load centre included).
# Origin: see README.md in this folder.
name: IEEE 39-bus, GridPACK's FIDVR load-centre case
base_mva: 100.0
frequency_hz: 60.0
