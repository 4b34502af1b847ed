# System data of the IEEE 39-bus (New England) case, PSS/E version.
# Origin: see README.md in this folder.
name: IEEE 39-bus, FIDVR load-centre case
base_mva: 100.0
frequency_hz: 60.0
