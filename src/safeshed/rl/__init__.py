"""The learning problem: the load-shedding environment, its reward and safety function, ARS."""
