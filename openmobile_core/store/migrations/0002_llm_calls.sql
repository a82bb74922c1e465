-- llm_calls: request hash (the cache key, one row per run) and re-ask count

ALTER TABLE llm_calls ADD COLUMN request_hash VARCHAR;

ALTER TABLE llm_calls ADD COLUMN reasks INTEGER DEFAULT 0;
