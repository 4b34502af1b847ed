"""Studies on the simulator: single runs, stability scans (critical clearing times), step
convergence and recovery reports (judged by the envelope of safeshed.envelope)."""
