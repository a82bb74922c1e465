"""SFT export and interop: LLaMA-Factory sharegpt, trajectory JSONL, Parquet and the official OpenMobile format."""
