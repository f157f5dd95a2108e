"""Run records: long-form parquet tables (atomic), rerun recordings, provenance."""
