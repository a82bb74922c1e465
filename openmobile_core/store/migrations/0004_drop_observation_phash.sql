-- observations: drop the unused phash column (hashes live in observation_phashes, per spec)

-- DuckDB cannot alter a table that has indexes: drop them around the change.

DROP INDEX idx_obs_session;

DROP INDEX idx_obs_run_app;

ALTER TABLE observations DROP COLUMN phash;

CREATE INDEX idx_obs_session ON observations(session_id);

CREATE INDEX idx_obs_run_app ON observations(run_id, app);
