"""Experiments and diagnostics too long for the tests (each file says what it measures)."""
