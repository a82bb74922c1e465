# The OpenMobile Factory's Prefect deployments (Prefect's own prefect.yaml format).
#
#   openmobile deploy                                    # registers every entry below (docs/deployments.md)
#   prefect deploy --prefect-file deploy/prefect.yaml --all   # the same with Prefect's CLI, from the project root
#   openmobile serve                                     # serves them all, with their schedules, from one process
#
# `openmobile deploy` / `serve` read this file with flows/deployments.py and register MODULE entrypoints
# (`flows.pipeline.pipeline_flow`), so a worker on any host whose venv has the project installed runs
# them; `prefect deploy` registers the file entrypoints with the pull step below instead.
#
# Names are stable (`<flow>/<deployment>`, e.g. `pipeline/openmobile-pipeline`): runs, schedules and
# automations refer to them. Every flow run is named `<run>-<stage>` and tagged `run:<id>`, `stage:<stage>`;
# the deployments add `openmobile` and `stage:<stage>`.
#
# Schedules ship INACTIVE (`active: false`): registering on a shared server must not start spending
# device hours or model budget by itself. Turn them on with `openmobile deploy --activate-schedules`,
# the deployment's page in the UI, or `prefect deployment schedule resume`.
#
# Parameters: flows started by a deployment read this host's configuration (OPENMOBILE_CONFIG or
# ./openmobile.yaml, OPENMOBILE_… variables: docs/operations.md), so only the run id and budgets live here.
# The run `catalog` is the one long-lived run the schedules extend: the nightly exploration skips every
# shard already done, so only newly listed apps (added to explore.apps) cost anything; the weekly
# pipeline continues that run through memory, synthesis, rollout and export.

name: openmobile-factory
prefect-version: 3.9.8

build: null
push: null
pull:
  # The worker runs each flow run in a fresh temporary directory: go back to the project root
  # (resolved when `prefect deploy` runs, from the directory it runs in).
  - prefect.deployments.steps.set_working_directory:
      directory: "{{ $PWD }}"

deployments:
  - name: openmobile-pipeline
    entrypoint: flows/pipeline.py:pipeline_flow
    description: "explore → memory → synthesize → rollout → export → analyze → report for one run"
    tags: [openmobile, "stage:pipeline"]
    work_pool: {name: openmobile}
    parameters:
      params: {run: catalog}
    schedules:
      - cron: "0 3 * * 0"          # weekly, Sunday 03:00
        timezone: UTC
        slug: weekly-pipeline
        active: false

  - name: openmobile-explore
    entrypoint: flows/explore.py:explore_flow
    description: "explore explore.apps; shards already done are skipped, so only new apps cost anything"
    tags: [openmobile, "stage:explore"]
    work_pool: {name: openmobile}
    parameters: {run: catalog}
    schedules:
      - cron: "0 2 * * *"          # nightly, 02:00
        timezone: UTC
        slug: nightly-explore
        active: false

  - name: openmobile-memory
    entrypoint: flows/memory.py:memory_flow
    description: "screen dedup, transition graph, functionality annotation, retrieval index"
    tags: [openmobile, "stage:memory"]
    work_pool: {name: openmobile}
    parameters: {run: catalog}

  - name: openmobile-synthesize
    entrypoint: flows/synthesize.py:synthesize_flow
    description: "memory-augmented task synthesis and the quality filter"
    tags: [openmobile, "stage:synthesize"]
    work_pool: {name: openmobile}
    parameters: {run: catalog}

  - name: openmobile-rollout
    entrypoint: flows/rollout.py:rollout_flow
    description: "policy-switching rollout of the accepted tasks"
    tags: [openmobile, "stage:rollout"]
    work_pool: {name: openmobile}
    parameters: {run: catalog, strategy: error_intervention}

  - name: openmobile-export
    entrypoint: flows/export.py:export_flow
    description: "SFT export (LLaMA-Factory sharegpt by default) to <data_dir>/export"
    tags: [openmobile, "stage:export"]
    work_pool: {name: openmobile}
    parameters: {run: catalog, format: llamafactory, overwrite: true}

  - name: rerun-failed
    entrypoint: flows/rerun.py:rerun_flow
    description: "re-run only the failed shards of a run (same run id, no duplicate rows); filter by stage and app"
    tags: [openmobile, "stage:rerun"]
    work_pool: {name: openmobile}
    parameters: {run: catalog}

  # One device shard (explore or rollout) on a device host's worker: the explore and rollout flows start
  # it when the store host's config sets orchestration.shard_deployment: shard/openmobile-shard and
  # storage.shared_url (docs/hosts.md). No parameters or schedule: the parent flow passes them all.
  # One process worker per emulator host, on its own pool, --limit = its devices:
  #   OPENMOBILE_CONFIG=/etc/openmobile/host.yaml openmobile worker --pool openmobile-devices
  - name: openmobile-shard
    entrypoint: flows/shard.py:shard_flow
    description: "one device shard (explore or rollout) on a device host; outputs through storage.shared_url"
    tags: [openmobile, "stage:shard"]
    work_pool: {name: openmobile-devices}
