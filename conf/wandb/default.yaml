# Weights & Biases logging of every training run (config, per-checkpoint success rates per
# regime, the learner's running statistics). Offline by default: no account, no network;
# `wandb sync runs/<experiment>/<agent>/seed_<k>/wandb/offline-run-*` uploads a run later.
mode: offline     # offline | online | disabled
project: devlearn
entity: null      # your wandb team or user, for mode=online
