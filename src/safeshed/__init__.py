"""safeshed: open replication of safe-ARS emergency load shedding on the IEEE 39-bus FIDVR case."""

__version__ = "0.1.0"
