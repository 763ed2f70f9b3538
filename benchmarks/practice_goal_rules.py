"""`python -m benchmarks.practice_goal_rules CHECKPOINT [--steps N] [--every N] [--seed K] [overrides]`

CHECKPOINT: an autonomous agent's (devlearn.train) or an abstraction alone
(benchmarks.abstraction --out, e.g. after random babbling): its RL problems are then posed
from its rules, untrained.

A diagnostic of the autonomous agent's failure on the task: is it what the agent
chooses to practise, or what its knowledge is?

The agent's abstraction is frozen as the checkpoint left it (no new landmarks, rules or
contexts). It then spends N timesteps of experience practising only the rules the
evaluation would use: for each goal in turn, the same goal-directed activation the
evaluator triggers (the most reliable rule whose consequent is the goal's event; its RL
policy into Good(CPT(r)), learning with Sarsa(lambda) and epsilon-greedy as in exploration;
then E1 by backchaining), in a training world with the block resets of paper 5. Every
`--every` timesteps it is evaluated on the shared trials of both regimes.

If the success rate climbs with practice, the knowledge suffices and exploration does not
practise what the task needs; if it stays at the floor, the rules and their RL problems
themselves fall short. Overrides (Hydra syntax) go to the config, e.g. eval.trials=50.
"""

from __future__ import annotations

import argparse
import json

import torch
from hydra import compose, initialize_config_dir
from tqdm import tqdm

from devlearn import config as project_config
from devlearn.checkpoints import load_learner_state, read_checkpoint
from devlearn.config import CONF_DIR
from devlearn.control.explore import Controller
from devlearn.registry import make_learner
from devlearn.task.evaluator import evaluate
from devlearn.world.world import ArmBlockWorld, WorldConfig


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("checkpoint")
    parser.add_argument("--steps", type=int, default=200_000, help="timesteps of practice")
    parser.add_argument("--every", type=int, default=50_000, help="evaluate every this many timesteps")
    parser.add_argument("--seed", type=int, default=0, help="trials, practice world and choices")
    parser.add_argument("overrides", nargs="*")
    args = parser.parse_intermixed_args()
    if args.steps < 0 or args.every <= 0:
        raise SystemExit("need --steps >= 0 and --every > 0")
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = compose(config_name="config", overrides=["agent=autonomous_2008", f"seed={args.seed}", *args.overrides])
    torch.set_num_threads(1)
    learner = make_learner(cfg.agent, project_config.learner_context(cfg))
    payload = read_checkpoint(args.checkpoint)
    if payload["agent"] == "abstraction":  # knowledge without an agent around it: pose its RL problems
        learner.abstraction.load_state_dict(payload["learner"]["abstraction"])
        learner.knowledge.refresh()
    else:
        load_learner_state(learner, args.checkpoint)
    knowledge, model = learner.knowledge, learner.abstraction
    world_config = project_config.world_config(cfg)
    trial_sets = {regime: project_config.trials(cfg, regime) for regime in ("hard", "uniform")}
    goals = [learner.goal_event(g) for g in range(len(learner.context.goals))]
    # the knowledge is frozen, so each goal's candidate rules (those whose consequent is its
    # event; the controller picks among them as it goes) stay the same rule numbers throughout
    goal_rules = {
        learner.context.goals[g].name: knowledge.backchainer.predictors(model.rules, event).tolist()
        for g, event in enumerate(goals)
    }
    predictors = {name: [model.describe_rule(r) for r in rules] for name, rules in goal_rules.items()}

    def practised() -> dict:
        """Each goal's rules with their RL problem's size, episodes and episodes that reached Good."""

        def problem_of(rule):
            problem = knowledge.problems.get(int(model.rules.uid[rule]))
            return (
                None
                if problem is None
                else (
                    f"{problem.n_states} states x {problem.n_actions} actions, "
                    f"{problem.episodes} episodes, {problem.reached} reached Good"
                )
            )

        return {
            name: [{"rule": model.describe_rule(r), "rl_problem": problem_of(r)} for r in rules]
            for name, rules in goal_rules.items()
            if rules
        }

    def report(at: int) -> None:
        rates = {}
        for regime, trials in trial_sets.items():
            result = evaluate(learner, trials, world_config, project_config.task(cfg))
            summary = result.summary()
            rates[regime] = {k: summary[k] for k in ("success_rate", "wrong_direction", "timeouts")}
        print(json.dumps({"practice_steps": at, **rates, "goal_rules": practised()}), flush=True)

    print(json.dumps({"checkpoint": args.checkpoint, "rules_for_each_goal": predictors}), flush=True)
    report(0)
    world = ArmBlockWorld(1, WorldConfig(**{**world_config.__dict__, "block_resets": True}), seed=args.seed + 101)
    controller = Controller(knowledge, torch.Generator().manual_seed(args.seed + 103))
    variables = world.reset()[0]
    for t in tqdm(range(1, args.steps + 1), desc="practice", unit="step", mininterval=2.0):
        # the goals take turns, one per activation (or babble, when no rule predicts the goal)
        goal = goals[(controller.activations + controller.babbles) % len(goals)]
        command = controller.act(model.spaces.code(variables)[None], variables[None], [goal], explore=True)[0]
        variables = world.step(command[None])[0]
        if t % args.every == 0:
            report(t)
    world.close()


if __name__ == "__main__":
    main()
