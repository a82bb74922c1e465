"""Thin Prefect task wrappers: take ids, paths and frozen configs; call one core function."""
