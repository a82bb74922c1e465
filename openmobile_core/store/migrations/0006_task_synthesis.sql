-- task synthesis: tasks (goal, scores, filter status, provenance, producers) and per-source progress

CREATE TABLE tasks (
    id VARCHAR PRIMARY KEY,
    run_id VARCHAR NOT NULL,
    app VARCHAR NOT NULL,
    strategy VARCHAR NOT NULL,
    source_id VARCHAR NOT NULL,
    source_screen_id VARCHAR,
    task_index INTEGER NOT NULL,
    instruction VARCHAR NOT NULL,
    reasoning VARCHAR,
    goal JSON,
    goal_status VARCHAR,
    scores JSON,
    score_total INTEGER,
    status VARCHAR NOT NULL,
    reason VARCHAR,
    provenance JSON,
    seed BIGINT,
    producer_backend VARCHAR,
    producer_model VARCHAR,
    producer_prompt_id VARCHAR,
    producer_prompt_version VARCHAR,
    producer_call_id VARCHAR,
    goal_producer_backend VARCHAR,
    goal_producer_model VARCHAR,
    goal_producer_prompt_id VARCHAR,
    goal_producer_prompt_version VARCHAR,
    goal_producer_call_id VARCHAR,
    judge_producer_backend VARCHAR,
    judge_producer_model VARCHAR,
    judge_producer_prompt_id VARCHAR,
    judge_producer_prompt_version VARCHAR,
    judge_producer_call_id VARCHAR,
    created_at TIMESTAMP DEFAULT current_timestamp
);

CREATE TABLE synthesis_sources (
    id VARCHAR PRIMARY KEY,
    run_id VARCHAR NOT NULL,
    app VARCHAR NOT NULL,
    strategy VARCHAR NOT NULL,
    source_id VARCHAR NOT NULL,
    status VARCHAR NOT NULL,
    error VARCHAR,
    error_transient BOOLEAN,
    tasks INTEGER DEFAULT 0,
    producer_backend VARCHAR,
    producer_model VARCHAR,
    producer_prompt_id VARCHAR,
    producer_prompt_version VARCHAR,
    producer_call_id VARCHAR,
    updated_at TIMESTAMP DEFAULT current_timestamp
);

CREATE INDEX idx_tasks_run_app ON tasks(run_id, app, strategy);

CREATE INDEX idx_sources_run_app ON synthesis_sources(run_id, app, strategy);
