"""devlearn: Mugan & Kuipers' undirected developmental learner on today's stack."""

__version__ = "0.1.0"
