"""The paper's figures and ours, one module per figure; each returns a matplotlib Figure."""
