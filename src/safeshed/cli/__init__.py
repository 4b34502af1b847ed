"""The ``safeshed`` command line: one module per command (``safeshed.cli.<command>``, each
with its ``add`` of the command's arguments and its ``run``), and ``arguments`` for what they
share; ``main`` runs them (``safeshed`` is ``safeshed.cli.main:main``). This file imports
nothing, so that a command's module, which imports ``safeshed.cli.arguments`` and so this
package, makes no cycle.

Every input is checked before anything is computed or written: the configuration files and
the settings given as arguments (against the workflow's schema, so a typo such as
``simulaton:`` is an error), the range of every other argument, the buses (against the
case) and the output paths. A bad one is a one-line error and exit status 2.
"""
