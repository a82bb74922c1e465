-- core tables: runs, shards, exploration, memory, llm calls

CREATE TABLE runs (
    id VARCHAR PRIMARY KEY,
    config JSON,
    seed BIGINT,
    code_version VARCHAR,
    created_at TIMESTAMP DEFAULT current_timestamp,
    updated_at TIMESTAMP DEFAULT current_timestamp
);

CREATE TABLE shards (
    id VARCHAR PRIMARY KEY,
    run_id VARCHAR NOT NULL,
    stage VARCHAR NOT NULL,
    app VARCHAR NOT NULL,
    slice VARCHAR NOT NULL DEFAULT '',
    status VARCHAR NOT NULL,
    attempts INTEGER NOT NULL DEFAULT 0,
    last_error VARCHAR,
    params JSON,
    flow_run_id VARCHAR,
    task_run_id VARCHAR,
    started_at TIMESTAMP,
    finished_at TIMESTAMP
);

CREATE TABLE metrics (
    id VARCHAR PRIMARY KEY,
    run_id VARCHAR NOT NULL,
    stage VARCHAR NOT NULL,
    app VARCHAR NOT NULL,
    name VARCHAR NOT NULL,
    value DOUBLE,
    created_at TIMESTAMP DEFAULT current_timestamp
);

CREATE TABLE sessions (
    id VARCHAR PRIMARY KEY,
    run_id VARCHAR NOT NULL,
    shard_id VARCHAR,
    app VARCHAR NOT NULL,
    session_index INTEGER NOT NULL,
    seed BIGINT,
    policy VARCHAR,
    device_serial VARCHAR,
    steps INTEGER,
    left_app_count INTEGER DEFAULT 0,
    created_at TIMESTAMP DEFAULT current_timestamp
);

CREATE TABLE observations (
    id VARCHAR PRIMARY KEY,
    run_id VARCHAR NOT NULL,
    session_id VARCHAR NOT NULL,
    app VARCHAR NOT NULL,
    step INTEGER NOT NULL,
    screenshot_sha VARCHAR NOT NULL,
    hierarchy VARCHAR,
    package VARCHAR,
    activity VARCHAR,
    width INTEGER,
    height INTEGER,
    phash VARCHAR,
    gt_state_id VARCHAR,
    created_at TIMESTAMP DEFAULT current_timestamp
);

CREATE TABLE transitions (
    id VARCHAR PRIMARY KEY,
    run_id VARCHAR NOT NULL,
    session_id VARCHAR NOT NULL,
    app VARCHAR NOT NULL,
    step INTEGER NOT NULL,
    from_observation_id VARCHAR NOT NULL,
    to_observation_id VARCHAR NOT NULL,
    action JSON NOT NULL,
    action_type VARCHAR NOT NULL,
    target_signature VARCHAR,
    target_label VARCHAR,
    target_class VARCHAR,
    target_bounds VARCHAR,
    changed BOOLEAN,
    left_app BOOLEAN DEFAULT false
);

CREATE TABLE blacklist (
    id VARCHAR PRIMARY KEY,
    run_id VARCHAR NOT NULL,
    app VARCHAR NOT NULL,
    signature VARCHAR NOT NULL,
    label VARCHAR,
    hits INTEGER DEFAULT 1
);

CREATE TABLE screens (
    id VARCHAR PRIMARY KEY,
    run_id VARCHAR NOT NULL,
    app VARCHAR NOT NULL,
    representative_observation_id VARCHAR NOT NULL,
    phash VARCHAR NOT NULL,
    member_count INTEGER NOT NULL,
    gt_state_id VARCHAR,
    annotation_status VARCHAR DEFAULT 'pending',
    annotation_error VARCHAR
);

CREATE TABLE screen_members (
    screen_id VARCHAR NOT NULL,
    observation_id VARCHAR NOT NULL,
    run_id VARCHAR NOT NULL,
    similarity DOUBLE,
    PRIMARY KEY (screen_id, observation_id)
);

CREATE TABLE neighbors (
    id VARCHAR PRIMARY KEY,
    run_id VARCHAR NOT NULL,
    app VARCHAR NOT NULL,
    screen_id VARCHAR NOT NULL,
    neighbor_id VARCHAR NOT NULL,
    direction VARCHAR NOT NULL,
    transition_count INTEGER NOT NULL
);

CREATE TABLE functionalities (
    id VARCHAR PRIMARY KEY,
    run_id VARCHAR NOT NULL,
    app VARCHAR NOT NULL,
    screen_id VARCHAR NOT NULL,
    type VARCHAR NOT NULL,
    label VARCHAR NOT NULL,
    description VARCHAR NOT NULL,
    element_bounds VARCHAR,
    embedding FLOAT[],
    embedding_model VARCHAR
);

CREATE TABLE llm_calls (
    id VARCHAR PRIMARY KEY,
    run_id VARCHAR,
    shard_id VARCHAR,
    role VARCHAR NOT NULL,
    model VARCHAR NOT NULL,
    prompt_id VARCHAR,
    prompt_version VARCHAR,
    status VARCHAR NOT NULL,
    response VARCHAR,
    error VARCHAR,
    tokens_in INTEGER,
    tokens_out INTEGER,
    cost DOUBLE,
    cost_known BOOLEAN,
    latency_s DOUBLE,
    attempts INTEGER,
    created_at TIMESTAMP DEFAULT current_timestamp
);

CREATE INDEX idx_obs_session ON observations(session_id);

CREATE INDEX idx_obs_run_app ON observations(run_id, app);

CREATE INDEX idx_tr_session ON transitions(session_id);

CREATE INDEX idx_shards_run ON shards(run_id, stage);
