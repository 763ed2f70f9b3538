"""Qualitative abstraction (paper section 2): quantity spaces, events, landmark cutpoints."""

from devlearn.qualitative.cutpoint import best_cutpoints, mdl_accepts  # noqa: F401
from devlearn.qualitative.quantity_space import QuantitySpaces  # noqa: F401
