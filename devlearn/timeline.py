"""The developmental timeline: when the agent learned what, and what it set out to do.

The paper (section 6) claims that exploration "begins with the contingencies close to the
agent's motor variables and progressively moves to external objects". Here that is
measured, from a training run's directory:

* **appearances**: every landmark and rule with the timestep it appeared (the abstraction's
  history, kept in each checkpoint), grouped by how far its variable is from the motors —
  a rule by its consequent E2's variable, a landmark by its own;
* **exploration**: per checkpoint interval, the share of the rules the agent set out to
  activate (devlearn/control/explore.py counts them by E2 variable) in each group.

`python -m devlearn.timeline RUN_DIR [--out DIR]` prints the summary as one JSON line and
draws both as timeline.png; given a checkpoint file instead (e.g. the babbling benchmark's
`--out`), the appearances alone.
"""

from __future__ import annotations

import json
from pathlib import Path

from devlearn.world.arm_block import ARM_BLOCK
from devlearn.world.declaration import WorldDeclaration, world_with_names

# The arm/block world's groups (the default world's): the timeline of another world takes its
# declaration's (`WorldDeclaration.groups`)
GROUPS: dict[str, tuple[str, ...]] = ARM_BLOCK.variable_groups
GROUP_OF = {name: group for group, names in GROUPS.items() for name in names}


def consequent_variable(rule: str, world: WorldDeclaration = ARM_BLOCK) -> str:
    """The variable of a rule's E2, from its description `<C : E1 => E2>`."""
    by_symbol = {v.symbol: v.name for v in world.variables}
    try:
        consequent = rule.split(" => ", 1)[1]
        return by_symbol[consequent.split(" -> ", 1)[0].strip()]
    except (IndexError, KeyError):
        raise ValueError(f"not a rule description in world {world.name!r}: {rule!r}") from None


def appearances(history: list[dict], world: WorldDeclaration = ARM_BLOCK) -> list[dict]:
    """Each landmark and rule of the history as {timestep, kind, variable, group, what}."""
    group_of = {name: group for group, names in world.variable_groups.items() for name in names}
    found = []
    for entry in history:
        if entry["kind"] == "landmark":
            variable, what = entry["variable"], f"{entry['variable']} = {entry['value']:.3g}"
        elif entry["kind"] == "rule":
            variable, what = consequent_variable(entry["rule"], world), entry["rule"]
        else:
            continue  # a rule replaced: its successor's own entry says what came
        found.append(
            {
                "timestep": int(entry["timestep"]),
                "kind": entry["kind"],
                "variable": variable,
                "group": group_of[variable],
                "what": what,
            }
        )
    return found


def exploration_shares(rows: list[dict], world: WorldDeclaration = ARM_BLOCK) -> list[dict]:
    """Per checkpoint interval (rows of knowledge.jsonl): the rules the agent set out to
    activate in it, and each group's share of them."""
    groups = world.variable_groups
    group_of = {name: group for group, names in groups.items() for name in names}
    shares, before = [], {}
    for row in rows:
        explored = row.get("training", {}).get("explored")
        if explored is None:
            continue
        counts = {group: 0 for group in groups}
        for variable, total in explored.items():
            counts[group_of[variable]] += total - before.get(variable, 0)
        before = explored
        total = sum(counts.values())
        if total:
            shares.append(
                {
                    "timestep": row["timestep"],
                    "activations": total,
                    "share": {g: counts[g] / total for g in groups},
                }
            )
    return shares


def summarise(found: list[dict], shares: list[dict], world: WorldDeclaration = ARM_BLOCK) -> dict:
    """Per group: the first rule and the first landmark, rules made in all; exploration's
    share in the first and the last interval."""
    groups = {}
    for group in world.variable_groups:
        rules = [a["timestep"] for a in found if a["group"] == group and a["kind"] == "rule"]
        landmarks = [a["timestep"] for a in found if a["group"] == group and a["kind"] == "landmark"]
        groups[group] = {
            "first_rule": min(rules) if rules else None,
            "rules_made": len(rules),
            "first_landmark": min(landmarks) if landmarks else None,
            "share_first": shares[0]["share"][group] if shares else None,
            "share_last": shares[-1]["share"][group] if shares else None,
        }
    return {"groups": groups, "intervals": len(shares)}


def load_run(path: str | Path) -> tuple[list[dict], list[dict], WorldDeclaration]:
    """knowledge.jsonl's rows, the last checkpoint's history and the world of a training run;
    or, for a checkpoint file (e.g. `benchmarks.abstraction --out`'s babbled knowledge), its
    history and world alone (no rows: babbling sets out to activate nothing)."""
    from devlearn.inspect import load_knowledge

    path = Path(path)
    if path.is_file():
        abstraction = load_knowledge(path)[0]
        return [], abstraction.history, world_with_names(abstraction.names)
    rows_path = path / "knowledge.jsonl"
    latest = path / "checkpoints" / "latest.json"
    if not rows_path.exists() or not latest.exists():
        raise FileNotFoundError(
            f"{path} is not an autonomous agent's run (knowledge.jsonl, checkpoints/) nor a checkpoint"
        )
    rows = [json.loads(line) for line in rows_path.read_text().splitlines() if line.strip()]
    last = json.loads(latest.read_text())
    abstraction, _ = load_knowledge(path / "checkpoints" / last["file"])
    # the abstraction's clock starts after the steps it did not see (agent.motor_map's stage):
    # its history goes on the run's timesteps
    unseen = int(last["step"]) - int(abstraction.timestep)
    history = [{**entry, "timestep": int(entry["timestep"]) + unseen} for entry in abstraction.history]
    return rows, history, world_with_names(abstraction.names)


def draw_timeline(
    found: list[dict], shares: list[dict], path: str | Path, title: str = "", world: WorldDeclaration = ARM_BLOCK
) -> Path:
    """Top: each rule (dot) and landmark (bar) at the timestep it appeared, one row per group.
    Bottom: each group's share of the rules set out to be activated, per interval."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from devlearn.pictures import save_figure

    groups = list(world.variable_groups)
    colours = plt.get_cmap("viridis")(range(0, 256, 256 // len(groups)))
    figure, (top, bottom) = plt.subplots(2, 1, figsize=(7.5, 5.6), sharex=True)
    for row, group in enumerate(groups):
        for kind, marker, offset in (("rule", "o", 0.12), ("landmark", "|", -0.18)):
            steps = [a["timestep"] for a in found if a["group"] == group and a["kind"] == kind]
            top.scatter(steps, [row + offset] * len(steps), marker=marker, s=14, color=colours[row], alpha=0.5, lw=1)
    top.set_yticks(range(len(groups)), groups)
    top.set_ylim(-0.6, len(groups) - 0.4)
    top.invert_yaxis()
    top.set_title(title or "when each rule (o) and landmark (|) appeared", fontsize=9)
    top.grid(alpha=0.3, axis="x")
    if shares:
        ends = [s["timestep"] for s in shares]
        starts = [0, *ends[:-1]]
        base = [0.0] * len(shares)
        for row, group in enumerate(groups):
            heights = [s["share"][group] for s in shares]
            widths = [end - start for start, end in zip(starts, ends)]
            bottom.bar(starts, heights, widths, bottom=base, align="edge", color=colours[row], label=group, lw=0)
            base = [b + h for b, h in zip(base, heights)]
        bottom.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    bottom.set_ylim(0, 1)
    bottom.set_ylabel("share of rules set out to activate", fontsize=8)
    bottom.set_xlabel("timesteps")
    return save_figure(figure, path)


def main(argv=None) -> None:
    import argparse

    parser = argparse.ArgumentParser(description="the developmental timeline of an autonomous agent's run")
    parser.add_argument("run_dir", help="a training run's directory, or a checkpoint file")
    parser.add_argument("--out", default=None, help="where timeline.png goes (default: the run directory)")
    args = parser.parse_args(argv)
    try:
        rows, history, world = load_run(args.run_dir)
    except (FileNotFoundError, ValueError) as error:
        raise SystemExit(f"error: {error}") from None
    found, shares = appearances(history, world), exploration_shares(rows, world)
    source = Path(args.run_dir)
    out = Path(args.out) if args.out else (source.parent if source.is_file() else source)
    title = f"{'/'.join(source.resolve().parts[-2:])}: when each rule (o) and landmark (|) appeared"
    figure = draw_timeline(found, shares, out / "timeline.png", title=title, world=world)
    print(json.dumps({**summarise(found, shares, world), "figure": str(figure)}))


if __name__ == "__main__":
    main()
