"""The shipped examples and ``cablebot init``: the files a new user starts from solve to the model."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from click.testing import CliRunner

from cablebot import solve
from cablebot.cli import app
from cablebot.examples import STARTERS, example_names, example_path, starter_text
from cablebot.files.routing_file import load_routing_file

ROOT = Path(__file__).parents[1]
runner = CliRunner()

# The paper's mixed routing at 10 mm (the checkpoint table of docs/model.md, an independent solver)
MIXED_TIP_10 = (34.4584, 77.6923, 147.9473)


def test_every_example_reads():
    names = example_names()
    assert {"paper_phi30", "paper_phi60", "paper_mixed", "paper_robot", "straight"} <= set(names)
    for stem in names:
        if not stem.endswith("_robot"):  # a robot file is read through the routings that point to it
            assert load_routing_file(example_path(stem)).cables, stem


def test_an_unknown_example_names_the_ones_there_are():
    with pytest.raises(Exception, match="paper_mixed"):
        example_path("nope")


def test_init_writes_a_file_that_solves_to_the_checkpoint(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    r = runner.invoke(app, ["init", "mine"])
    assert r.exit_code == 0, r.output
    text = (tmp_path / "mine.yaml").read_text()
    assert text.startswith("#") and "phi[k]" in text  # commented, to be edited
    spec = load_routing_file(tmp_path / "mine.yaml")
    assert spec.name == "mine"
    assert (spec.robot.L0, spec.robot.n, spec.robot.a, spec.robot.holes) == (180, 9, 8, 12)
    profile = solve(spec.robot, spec.routing, 10.0)
    assert np.abs(profile.tip - MIXED_TIP_10).max() < 1.5e-4
    r = runner.invoke(app, ["solve", "mine.yaml", "-d", "10", "--json"])
    assert r.exit_code == 0 and "mine_d10.csv" in r.stdout


def test_init_never_overwrites(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "mine.yaml").write_text("keep me\n")
    for args in (["init", "mine"], ["init", "mine.yaml"], ["init", "other", "-o", "mine.yaml"]):
        r = runner.invoke(app, args)
        assert r.exit_code == 2, args
        assert r.stderr.strip() == (
            "error: mine.yaml: exists: not overwritten (remove it, or give another NAME or -o PATH)"
        )
    assert (tmp_path / "mine.yaml").read_text() == "keep me\n"


def test_init_to_stdout_and_to_a_path(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    r = runner.invoke(app, ["init", "mine", "-o", "-"])
    assert r.exit_code == 0 and r.stderr == ""
    assert yaml.safe_load(r.stdout)["name"] == "mine"
    assert not list(tmp_path.iterdir())
    r = runner.invoke(app, ["init", "mine", "-o", "sub/dir/start.yaml"])
    assert r.exit_code == 0
    assert load_routing_file(tmp_path / "sub/dir/start.yaml").name == "mine"


@pytest.mark.parametrize("name", ["", "a/b", "../x", "-", " x"])
def test_init_refuses_what_is_not_a_name(tmp_path, monkeypatch, name):
    monkeypatch.chdir(tmp_path)
    r = runner.invoke(app, ["init", "--", name])
    assert r.exit_code == 2 and r.stderr.startswith("error: NAME: ")
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("robot", sorted(STARTERS))
def test_every_starter_is_a_routing_file(tmp_path, robot):
    path = tmp_path / "s.yaml"
    path.write_text(starter_text("s", robot))
    spec = load_routing_file(path)
    example = load_routing_file(example_path(STARTERS[robot][0])) if robot != "paper" else None
    assert spec.name == "s" and (example is None or (spec.robot, spec.cables) == (example.robot, example.cables))
    # and the command its header and `cablebot init` suggest runs
    r = runner.invoke(app, ["solve", str(path), *STARTERS[robot][1].split(), "--json"])
    assert r.exit_code == 0, r.output


@pytest.mark.parametrize("name", ["yes", "off", "null", "1e3", "0x1F", "017"])
def test_a_starter_named_as_a_yaml_word_keeps_its_name(tmp_path, name):
    text = starter_text(name, "two_section")  # (the paper starter writes its name the same way)
    path = tmp_path / "s.yaml"
    path.write_text(text)
    assert load_routing_file(path).name == name
    assert yaml.safe_load(text)["name"] == name and yaml.safe_load(starter_text(name))["name"] == name
