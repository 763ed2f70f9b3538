"""Learners the autonomous agent is measured against, and two reference controllers."""
