# Weights & Biases logging of every training run (config, per-checkpoint success rates per
# regime, the learner's running statistics). Offline by default: no account, no network;
# `wandb sync runs/<experiment>/<agent>/seed_<k>/wandb/offline-run-*` uploads a run later.
mode: offline     # offline | online | disabled
project: devlearn
entity: null      # your wandb team or user, for mode=online
media: true       # our choice: at each checkpoint, log pictures of what the learner knows (devlearn/pictures.py: the goals' rules' CPTs and plans) and one evaluation trial of the first regime as an animation (devlearn/replays.py); kept in the run's media/ too
media_rules: 4    # our choice: pictures of at most 4 rules (the goals' rules first) per checkpoint
