"""benchmarks.tuning_curves: the tuning runs' curves kept, and a switch compared seed by seed."""

import json

import pytest

from benchmarks import tuning_curves


def fake_run(directory, seed, rates):
    """A finished run directory: config.yaml (its seed), summary.json, curve.csv."""
    directory.mkdir(parents=True)
    (directory / "config.yaml").write_text(f"seed: {seed}\n")
    (directory / "summary.json").write_text(json.dumps({"steps": 20_000 * (len(rates) - 1)}))
    lines = ["timestep,regime,successes,trials,success_rate"]
    for i, rate in enumerate(rates):
        for regime in ("hard", "uniform"):
            lines.append(f"{20_000 * i},{regime},{round(rate * 100)},100,{rate}")
    (directory / "curve.csv").write_text("\n".join(lines) + "\n")
    return directory


def test_stored_curves_compare_seed_by_seed_and_refuse_a_results_seed(tmp_path):
    store = tmp_path / "curves.csv"
    base = [fake_run(tmp_path / f"a{s}", s, [0.0, 0.2, 0.4 + 0.1 * (s - 100)]) for s in (100, 101, 102)]
    switch = [fake_run(tmp_path / f"b{s}", s, [0.0, 0.5, 0.6 + 0.1 * (s - 100)]) for s in (100, 101)]
    base[1] = fake_run(tmp_path / "a101swing", 101, [0.0, 0.7, 0.5])  # a fall of 0.2: one swing
    assert tuning_curves.add("default", base, store) == [100, 101, 102]
    tuning_curves.add("switch", switch, store)
    tuning_curves.add("switch", switch[:1], store)  # re-adding a seed replaces its rows
    assert len(tuning_curves.read(store)) == 2 * 3 * (3 + 2)
    table = tuning_curves.compare("default", "switch", late=20_000, store=store)
    assert "| 100 | 0.40 / 0.30 | 0.60 / 0.55 |" in table and "| 102 |" not in table  # paired seeds only
    assert "final, mean of 2 | 0.450 | 0.650 (paired +0.200" in table
    assert "| drops of >= 0.20 between checkpoints, 2 seeds | 1 | 0 |" in table
    with pytest.raises(SystemExit, match="results seed"):
        tuning_curves.add("default", [fake_run(tmp_path / "results", 3, [0.0, 0.5])], store)
    unfinished = fake_run(tmp_path / "unfinished", 103, [0.0, 0.5])
    (unfinished / "summary.json").unlink()
    with pytest.raises(SystemExit, match="not finished"):
        tuning_curves.add("default", [unfinished], store)
