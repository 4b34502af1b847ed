"""safeshed: open replication of safe-ARS emergency load shedding on the IEEE 39-bus FIDVR case."""

from safeshed import jitcache

__version__ = "0.1.0"

# before any module of the package compiles (see jitcache)
jitcache.configure()
