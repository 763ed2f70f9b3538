"""The learned abstraction (paper section 2): events, contingencies, rules, contexts, CPTs."""

from devlearn.model.abstraction import Abstraction, AbstractionConfig, save_abstraction  # noqa: F401
