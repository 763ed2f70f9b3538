# `python -m devlearn.evaluate`: the primary config, printing one JSON line and writing nothing.
defaults:
  - config
  - override hydra/hydra_logging: disabled
  - override hydra/job_logging: disabled
  - _self_

hydra:
  output_subdir: null
  run:
    dir: .
