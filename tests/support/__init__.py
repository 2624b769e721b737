"""Helpers shared by the tests: oracles, strategies, synthetic data, process and pty helpers."""
