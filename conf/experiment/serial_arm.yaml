# @package _global_
# The paper's experiment on the serial arm (docs/serial_arm.md): the learners the arm/block
# world's figures compare, 5 seeds x 340,000 timesteps, checkpoints every 20,000, 100 trials
# per regime, as conf/experiment/paper.yaml. Run it as a sweep:
#   python -m devlearn.train -m +experiment=serial_arm
# then `python -m devlearn.plot runs/serial_arm`.
defaults:
  - override /env: serial_arm
  - override /hydra/launcher: local
experiment_name: serial_arm
train:
  steps: 340000
  checkpoint_every: 20000
  regimes: [hard, uniform]
  threads: 1          # our choice: one torch thread per run, runs in parallel instead
hydra:
  sweeper:
    params:
      agent: autonomous,autonomous_2008,dqn,tile_sarsa   # the learners on the serial arm, the longest first
      seed: 0,1,2,3,4                                    # paper §5: five agents of each kind
