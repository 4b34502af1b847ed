"""The typed settings of the configuration's sections, one module per section, each with the
rules within its section: what safeshed.config turns a checked mapping into. This layer sits
below safeshed.config and imports nothing of the package but safeshed.errors, so that every
layer above (the case, the simulator, the learning, the evaluation, the command line) can take
a Config without an import cycle (tests/test_layers.py)."""
