"""Forward-only schema migrations; each entry is applied once and recorded in ``schema_version``."""

from __future__ import annotations

# (version, description, statements). Never edit a released entry: append a new one.
MIGRATIONS: list[tuple[int, str, list[str]]] = [
    (
        1,
        "core tables: runs, shards, exploration, memory, llm calls",
        [
            """CREATE TABLE runs (
                id VARCHAR PRIMARY KEY,
                config JSON,
                seed BIGINT,
                code_version VARCHAR,
                created_at TIMESTAMP DEFAULT current_timestamp,
                updated_at TIMESTAMP DEFAULT current_timestamp
            )""",
            """CREATE TABLE shards (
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
            )""",
            """CREATE TABLE metrics (
                id VARCHAR PRIMARY KEY,
                run_id VARCHAR NOT NULL,
                stage VARCHAR NOT NULL,
                app VARCHAR NOT NULL,
                name VARCHAR NOT NULL,
                value DOUBLE,
                created_at TIMESTAMP DEFAULT current_timestamp
            )""",
            """CREATE TABLE sessions (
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
            )""",
            """CREATE TABLE observations (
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
            )""",
            """CREATE TABLE transitions (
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
            )""",
            """CREATE TABLE blacklist (
                id VARCHAR PRIMARY KEY,
                run_id VARCHAR NOT NULL,
                app VARCHAR NOT NULL,
                signature VARCHAR NOT NULL,
                label VARCHAR,
                hits INTEGER DEFAULT 1
            )""",
            """CREATE TABLE screens (
                id VARCHAR PRIMARY KEY,
                run_id VARCHAR NOT NULL,
                app VARCHAR NOT NULL,
                representative_observation_id VARCHAR NOT NULL,
                phash VARCHAR NOT NULL,
                member_count INTEGER NOT NULL,
                gt_state_id VARCHAR,
                annotation_status VARCHAR DEFAULT 'pending',
                annotation_error VARCHAR
            )""",
            """CREATE TABLE screen_members (
                screen_id VARCHAR NOT NULL,
                observation_id VARCHAR NOT NULL,
                run_id VARCHAR NOT NULL,
                similarity DOUBLE,
                PRIMARY KEY (screen_id, observation_id)
            )""",
            """CREATE TABLE neighbors (
                id VARCHAR PRIMARY KEY,
                run_id VARCHAR NOT NULL,
                app VARCHAR NOT NULL,
                screen_id VARCHAR NOT NULL,
                neighbor_id VARCHAR NOT NULL,
                direction VARCHAR NOT NULL,
                transition_count INTEGER NOT NULL
            )""",
            """CREATE TABLE functionalities (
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
            )""",
            """CREATE TABLE llm_calls (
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
            )""",
            "CREATE INDEX idx_obs_session ON observations(session_id)",
            "CREATE INDEX idx_obs_run_app ON observations(run_id, app)",
            "CREATE INDEX idx_tr_session ON transitions(session_id)",
            "CREATE INDEX idx_shards_run ON shards(run_id, stage)",
        ],
    ),
    (
        2,
        "llm_calls: request hash (the cache key, one row per run) and re-ask count",
        [
            "ALTER TABLE llm_calls ADD COLUMN request_hash VARCHAR",
            "ALTER TABLE llm_calls ADD COLUMN reasks INTEGER DEFAULT 0",
        ],
    ),
    (
        3,
        "memory: pHash cache per hash spec, screen and functionality ordinals, lookup indexes",
        [
            """CREATE TABLE observation_phashes (
                observation_id VARCHAR NOT NULL,
                spec VARCHAR NOT NULL,
                run_id VARCHAR NOT NULL,
                phash VARCHAR NOT NULL,
                PRIMARY KEY (observation_id, spec)
            )""",
            "ALTER TABLE screens ADD COLUMN ordinal INTEGER",
            "ALTER TABLE functionalities ADD COLUMN ordinal INTEGER",
            "CREATE INDEX idx_screens_run_app ON screens(run_id, app)",
            "CREATE INDEX idx_members_run ON screen_members(run_id)",
            "CREATE INDEX idx_neighbors_run_app ON neighbors(run_id, app)",
            "CREATE INDEX idx_func_run_app ON functionalities(run_id, app)",
            "CREATE INDEX idx_tr_run_app ON transitions(run_id, app)",
        ],
    ),
    (
        4,
        "observations: drop the unused phash column (hashes live in observation_phashes, per spec)",
        [
            # DuckDB cannot alter a table that has indexes: drop them around the change.
            "DROP INDEX idx_obs_session",
            "DROP INDEX idx_obs_run_app",
            "ALTER TABLE observations DROP COLUMN phash",
            "CREATE INDEX idx_obs_session ON observations(session_id)",
            "CREATE INDEX idx_obs_run_app ON observations(run_id, app)",
        ],
    ),
    (
        5,
        "provenance of annotations (backend, model, prompt, call) on functionalities and screens; failure kind",
        [
            *(
                f"ALTER TABLE {table} ADD COLUMN {column} VARCHAR"
                for table in ("functionalities", "screens")
                for column in (
                    "producer_backend",
                    "producer_model",
                    "producer_prompt_id",
                    "producer_prompt_version",
                    "producer_call_id",
                )
            ),
            # Whether a failed annotation may succeed on an automatic retry (rate limit, 5xx) or not.
            "ALTER TABLE screens ADD COLUMN annotation_error_transient BOOLEAN",
        ],
    ),
    (
        6,
        "task synthesis: tasks (goal, scores, filter status, provenance, producers) and per-source progress",
        [
            """CREATE TABLE tasks (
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
            )""",
            """CREATE TABLE synthesis_sources (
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
            )""",
            "CREATE INDEX idx_tasks_run_app ON tasks(run_id, app, strategy)",
            "CREATE INDEX idx_sources_run_app ON synthesis_sources(run_id, app, strategy)",
        ],
    ),
]

LATEST_VERSION = MIGRATIONS[-1][0]
