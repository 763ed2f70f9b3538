"""The learned abstraction (paper section 2): events, contingencies, rules, contexts, CPTs."""

from devlearn.model.abstraction import Abstraction, AbstractionConfig  # noqa: F401
