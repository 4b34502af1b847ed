"""Evaluation of trained policies and baselines: runs, metrics, statistics over seeds."""
