-- provenance of annotations (backend, model, prompt, call) on functionalities and screens; failure kind

ALTER TABLE functionalities ADD COLUMN producer_backend VARCHAR;

ALTER TABLE functionalities ADD COLUMN producer_model VARCHAR;

ALTER TABLE functionalities ADD COLUMN producer_prompt_id VARCHAR;

ALTER TABLE functionalities ADD COLUMN producer_prompt_version VARCHAR;

ALTER TABLE functionalities ADD COLUMN producer_call_id VARCHAR;

ALTER TABLE screens ADD COLUMN producer_backend VARCHAR;

ALTER TABLE screens ADD COLUMN producer_model VARCHAR;

ALTER TABLE screens ADD COLUMN producer_prompt_id VARCHAR;

ALTER TABLE screens ADD COLUMN producer_prompt_version VARCHAR;

ALTER TABLE screens ADD COLUMN producer_call_id VARCHAR;

-- Whether a failed annotation may succeed on an automatic retry (rate limit, 5xx) or not.
ALTER TABLE screens ADD COLUMN annotation_error_transient BOOLEAN;
