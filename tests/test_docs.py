"""The README stays true: every `python -m devlearn.…` command in its code blocks composes
(Hydra apps) or parses (the others), and its results table is what results/ holds."""

import itertools
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from hydra.core.override_parser.overrides_parser import OverridesParser

from devlearn.config import CONF_DIR
from devlearn.plot import TABLE_END, readme_table, table_start

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
HYDRA_APPS = {"devlearn.train": "config", "devlearn.tune": "config", "devlearn.evaluate": "evaluate"}


def readme_commands() -> list[list[str]]:
    """Each `python -m devlearn.X ...` in the README's shell blocks, as argv after `-m`
    (comments dropped, `&&` chains split)."""
    commands = []
    for block in re.findall(r"```(?:bash|sh)\n(.*?)```", README.read_text(), re.S):
        for line in block.splitlines():
            for part in line.split("&&"):
                words = shlex.split(part, comments=True)
                if words[:2] == ["python", "-m"] and words[2].startswith("devlearn."):
                    commands.append(words[2:])
    return commands


COMMANDS = readme_commands()


def test_the_readme_shows_commands_for_every_entry_point():
    modules = {command[0] for command in COMMANDS}
    assert {"devlearn.train", "devlearn.evaluate", "devlearn.tune", "devlearn.plot", "devlearn.inspect"} <= modules


@pytest.mark.parametrize("command", [c for c in COMMANDS if c[0] in HYDRA_APPS], ids=" ".join)
def test_a_readme_hydra_command_composes(command):
    module, arguments = command[0], [a for a in command[1:] if a not in ("-m", "--multirun")]
    if module == "devlearn.evaluate":
        from devlearn.evaluate import replay_flag

        arguments = replay_flag(arguments)  # --replay DIR is eval.replay_dir=DIR
    if module == "devlearn.tune" and arguments[:1] == ["report"]:
        return  # the study's report reads a finished study, not a config
    parsed = OverridesParser.create().parse_overrides(arguments)
    choices = [
        [f"{o.get_key_element()}={v}" for v in o.sweep_string_iterator()] if o.is_sweep_override() else [o.input_line]
        for o in parsed
    ]
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        for overrides in itertools.product(*choices):  # every run a sweep would launch
            cfg = compose(config_name=HYDRA_APPS[module], overrides=list(overrides), return_hydra_config=True)
            assert cfg.agent.name


@pytest.mark.parametrize("command", [c for c in COMMANDS if c[0] not in HYDRA_APPS], ids=" ".join)
def test_a_readme_command_line_tool_knows_its_options(command):
    done = subprocess.run([sys.executable, "-m", command[0], "--help"], capture_output=True, text=True, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    for option in (a.split("=")[0] for a in command[1:] if a.startswith("--")):
        assert option in done.stdout, f"{command[0]} has no option {option}"


@pytest.mark.parametrize("sweep", ["results", "results/serial_arm", "results/serial_arm_long"])
def test_the_readme_results_table_is_what_results_holds(sweep):
    text, start = README.read_text(), table_start(sweep)
    assert start in text, f"the README has no generated results table of {sweep}"
    shown = text.split(start, 1)[1].split(TABLE_END, 1)[0].strip()
    assert shown == readme_table(ROOT / sweep).strip(), f"run `python -m devlearn.plot {sweep} --readme README.md`"


@pytest.mark.parametrize("results", ["results", "results/serial_arm", "results/serial_arm_long"])
def test_the_results_readme_lists_every_committed_run_as_its_provenance_says(results):
    from devlearn.results import RUNS_END, runs_start, runs_table

    text, start = (ROOT / results / "README.md").read_text(), runs_start(results)
    assert start in text, f"{results}/README.md has no generated table of runs"
    shown = text.split(start, 1)[1].split(RUNS_END, 1)[0].strip()
    assert shown == runs_table(ROOT / results).strip(), (
        f"run `python -m devlearn.results {results} --write {results}/README.md`"
    )
