"""The power-system case: data tables, the FIDVR load-centre modification, Y-bus, power flow."""
