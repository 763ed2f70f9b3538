# Weights & Biases logging of every training run (config, per-checkpoint success rates per
# regime, the learner's running statistics). Offline by default: no account, no network;
# `wandb sync runs/<experiment>/<agent>/seed_<k>/wandb/offline-run-*` uploads a run later.
mode: offline     # offline | online | disabled
project: devlearn
entity: null      # your wandb team or user, for mode=online
media: true       # log pictures of the goals' rules and one replayed trial at each checkpoint (also in the run's media/); our choice
media_rules: 4    # our choice: pictures of at most 4 rules (the goals' rules first) per checkpoint
