"""deploy/ui_screenshots.py against a real ``prefect server start`` and its UI: a tiny pipeline run
started the way the CLI starts flows (its environment, so its logs must reach the Logs tab), then the
script's PNGs, checked for content and for the run's names in the pages' text. Skips without
Chromium; the script's clear errors are checked without it."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from PIL import Image, ImageStat

from tests.fakes.prefect_server import base_env, free_port, running_server

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "deploy" / "ui_screenshots.py"
APPS = ["com.google.android.contacts", "com.android.settings"]
RUN = "ui"
HAS_CHROMIUM = any(shutil.which(n) for n in ("chromium", "chromium-browser", "google-chrome", "chrome"))

# The pipeline in a subprocess, importing the CLI's entry first so the flow runs with the CLI's
# process environment (its Prefect logging settings) and the API URL of the server under test.
PIPELINE = """
import json, sys
import openmobile_cli.main  # noqa: F401  (the CLI's environment defaults)
from flows.pipeline import PipelineParams, StageBudgets, StageSwitches, pipeline_flow
run, data, apps = sys.argv[1], sys.argv[2], sys.argv[3].split(",")
config = {"data_dir": data, "devices": {"spec": "sim:2"}, "orchestration": {"retries": 0, "retry_delay": 0},
          "rollout": {"tasks_per_shard": 1, "max_steps": 8}}
params = PipelineParams(run=run, apps=apps, stages=StageSwitches(analyze=False),
                        budgets=StageBudgets(sessions_per_app=1, steps=4, rollout_limit=1))
print(json.dumps(sorted(pipeline_flow(params=params, config=config))))
"""


def _script(*args: str, env: dict[str, str], timeout: float = 180) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, str(SCRIPT), *args],
        env=env,
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=timeout,
    )


@pytest.fixture(scope="module")
def shots(tmp_path_factory):
    """One server, one pipeline run, one run of the script over it: (manifest, output dir)."""
    tmp = tmp_path_factory.mktemp("ui")
    with running_server(tmp / "prefect") as server:
        env = server.env(PYTHONPATH=str(ROOT))
        ran = subprocess.run(
            [sys.executable, "-c", PIPELINE, RUN, str(tmp / "data"), ",".join(APPS)],
            env=env, cwd=tmp, capture_output=True, text=True, timeout=300,
        )  # fmt: skip
        assert ran.returncode == 0, ran.stderr[-3000:]
        assert json.loads(ran.stdout.strip().splitlines()[-1]) == [
            "explore", "export", "memory", "rollout", "synthesize",
        ]  # fmt: skip
        out = tmp / "shots"
        # No --run: the script finds the latest pipeline flow run itself.
        made = _script("--api", server.api_url, "--out", str(out), "--only", "pipeline-run", "stage-task",
                       "table", "logs", env=env)  # fmt: skip
        assert made.returncode == 0, made.stderr[-3000:]
        yield json.loads((out / "pages.json").read_text()), out


@pytest.mark.prefect
@pytest.mark.slow
@pytest.mark.network
@pytest.mark.skipif(not HAS_CHROMIUM, reason="headless Chromium is not installed (apt-get install chromium)")
def test_pages_show_the_run(shots) -> None:
    manifest, out = shots
    pages = {p["name"]: p for p in manifest["pages"]}
    assert manifest["run"] == RUN
    assert set(pages) == {
        "01-pipeline-run", "02-stage-task-runs", "04-table-artifact", "06-logs",
    }  # fmt: skip
    for page in pages.values():
        png = out / page["file"]
        image = Image.open(png).convert("RGB")
        # The table page is taken wider so its last columns (model calls, cost) do not scroll away.
        width = 1800 if page["name"] == "04-table-artifact" else 1440
        assert image.size[0] == width and image.size[1] >= 800, page
        # Not a blank or single-colour page: real text and widgets give spread and many colours.
        assert max(ImageStat.Stat(image).stddev) > 20, f"{png} looks blank"
        assert len(image.getcolors(maxcolors=1 << 16) or range(1 << 16)) > 16, f"{png} has too few colours"
        assert png.stat().st_size < 200_000, f"{png} is too large for the docs"
    assert f"{RUN}-pipeline" in pages["01-pipeline-run"]["text"]
    assert f"{RUN}-explore" in pages["01-pipeline-run"]["text"]
    stage = pages["02-stage-task-runs"]["text"]
    assert all(f"explore:{app}" in stage for app in APPS) and f"run:{RUN}" in stage
    table = pages["04-table-artifact"]["text"]
    assert f"explore-{RUN}-apps" in table and all(app in table for app in APPS)
    assert "model calls" in table and "cost" in table
    # The flow's own INFO lines reached the API although the CLI keeps Prefect's console quiet.
    assert f"explore run {RUN} (seed" in pages["06-logs"]["text"]


@pytest.mark.skipif(not HAS_CHROMIUM, reason="without Chromium the missing-Chromium error comes first")
def test_unreachable_server_is_a_clear_error(tmp_path) -> None:
    api = f"http://127.0.0.1:{free_port()}/api"
    env = base_env(tmp_path)
    made = _script("--api", api, "--out", str(tmp_path / "out"), env=env, timeout=60)
    assert made.returncode == 2
    assert f"Prefect server at {api} is unreachable" in made.stderr
    assert not (tmp_path / "out").exists()


def test_missing_chromium_is_a_clear_error(tmp_path) -> None:
    env = base_env(tmp_path)
    env["PATH"] = str(tmp_path)  # no chromium on it; the script runs by absolute interpreter path
    made = _script("--api", "http://127.0.0.1:9/api", "--out", str(tmp_path / "out"), env=env, timeout=60)
    assert made.returncode == 2
    assert "headless Chromium not found" in made.stderr and "apt-get install chromium" in made.stderr


def test_no_api_url_is_a_clear_error(tmp_path) -> None:
    env = {k: v for k, v in base_env(tmp_path).items() if k != "PREFECT_API_URL"}
    made = _script("--out", str(tmp_path / "out"), env=env, timeout=60)
    assert made.returncode == 2 and "no Prefect API URL" in made.stderr
