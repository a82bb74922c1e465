"""deploy/prefect.yaml as flows/deployments.py reads it (no server): the shipped deployments, and the
clear errors a malformed file gets before anything is registered."""

from __future__ import annotations

import inspect

import pytest
import yaml

from flows.deployments import DEFAULT_FILE, build, load_specs, select
from openmobile_core.errors import ConfigError

pytestmark = pytest.mark.prefect


def test_the_shipped_file_has_every_stage_with_stable_names_and_paused_schedules():
    specs = load_specs(DEFAULT_FILE)
    assert [s.full_name for s in specs] == [
        "pipeline/openmobile-pipeline", "explore/openmobile-explore", "memory/openmobile-memory",
        "synthesize/openmobile-synthesize", "rollout/openmobile-rollout", "export/openmobile-export",
        "rerun/rerun-failed", "shard/openmobile-shard",
    ]  # fmt: skip
    for spec in specs:
        # Device shards go to the device hosts' own pool (docs/hosts.md); everything else to the store host's.
        assert spec.work_pool == ("openmobile-devices" if spec.name == "openmobile-shard" else "openmobile")
        assert "openmobile" in spec.tags
        assert any(t.startswith("stage:") for t in spec.tags)
        assert set(spec.parameters) <= set(inspect.signature(spec.flow().fn).parameters)
        assert all(not s.active for s in spec.schedules)  # examples ship paused (docs/deployments.md)
    schedules = {s.name: [(x.slug, x.cron) for x in s.schedules] for s in specs if s.schedules}
    assert schedules == {
        "openmobile-pipeline": [("weekly-pipeline", "0 3 * * 0")],
        "openmobile-explore": [("nightly-explore", "0 2 * * *")],
    }
    deployment = build(specs[0], pools={"openmobile": "lab-pool"})
    assert deployment.entrypoint == "flows.pipeline.pipeline_flow" and deployment.work_pool_name == "lab-pool"
    assert [s.active for s in deployment.schedules] == [False]
    assert [s.name for s in select(specs, ["rerun-failed", "explore/openmobile-explore"])] == [
        "rerun-failed", "openmobile-explore"
    ]  # fmt: skip
    with pytest.raises(ConfigError, match="no deployment named nope"):
        select(specs, ["nope"])


ENTRY = {"name": "x", "entrypoint": "flows/explore.py:explore_flow", "parameters": {"run": "r"}}


@pytest.mark.parametrize(
    "entry, problem",
    [
        ({**ENTRY, "colour": "red"}, "unknown key"),
        ({**ENTRY, "entrypoint": "flows.explore:explore_flow"}, "entrypoint must look like"),
        ({**ENTRY, "schedules": [{"cron": "0 2 * * *", "interval": 60}]}, "exactly one of cron, interval"),
        ({**ENTRY, "schedules": [{"interval": -5}]}, "positive number of seconds"),
        ({**ENTRY, "schedules": [{"cron": "0 2 * * *", "every": "day"}]}, "unknown key"),
        ({**ENTRY, "parameters": ["run"]}, "parameters must be a mapping"),
    ],
)
def test_a_malformed_entry_is_refused_naming_it(tmp_path, entry, problem):
    path = tmp_path / "prefect.yaml"
    path.write_text(yaml.safe_dump({"deployments": [entry]}))
    with pytest.raises(ConfigError, match=problem):
        load_specs(path)


def test_duplicates_and_parameters_the_flow_does_not_take_are_refused(tmp_path):
    path = tmp_path / "prefect.yaml"
    path.write_text(yaml.safe_dump({"deployments": [ENTRY, ENTRY]}))
    with pytest.raises(ConfigError, match="appear twice"):
        load_specs(path)
    path.write_text(yaml.safe_dump({"deployments": [{**ENTRY, "parameters": {"run": "r", "sessions": 3}}]}))
    (spec,) = load_specs(path)
    with pytest.raises(ConfigError, match="sessions are not parameters of flow explore"):
        build(spec)
    path.write_text("deployments: []\n")
    with pytest.raises(ConfigError, match="no `deployments:` list"):
        load_specs(path)
