-- shard_outputs: shard files from other hosts ingested into this store, one row per manifest

CREATE TABLE shard_outputs (
    manifest_sha VARCHAR PRIMARY KEY,
    shard_id VARCHAR NOT NULL,
    run_id VARCHAR NOT NULL,
    stage VARCHAR NOT NULL,
    attempt INTEGER NOT NULL,
    status VARCHAR NOT NULL,
    host VARCHAR,
    flow_run_id VARCHAR,
    manifest_url VARCHAR NOT NULL,
    row_counts JSON,
    rows_added JSON,
    blobs INTEGER,
    blobs_added INTEGER,
    ingested_at TIMESTAMP DEFAULT current_timestamp
);

CREATE INDEX idx_shard_outputs_shard ON shard_outputs(run_id, shard_id);
