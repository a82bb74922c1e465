-- memory: pHash cache per hash spec, screen and functionality ordinals, lookup indexes

CREATE TABLE observation_phashes (
    observation_id VARCHAR NOT NULL,
    spec VARCHAR NOT NULL,
    run_id VARCHAR NOT NULL,
    phash VARCHAR NOT NULL,
    PRIMARY KEY (observation_id, spec)
);

ALTER TABLE screens ADD COLUMN ordinal INTEGER;

ALTER TABLE functionalities ADD COLUMN ordinal INTEGER;

CREATE INDEX idx_screens_run_app ON screens(run_id, app);

CREATE INDEX idx_members_run ON screen_members(run_id);

CREATE INDEX idx_neighbors_run_app ON neighbors(run_id, app);

CREATE INDEX idx_func_run_app ON functionalities(run_id, app);

CREATE INDEX idx_tr_run_app ON transitions(run_id, app);
