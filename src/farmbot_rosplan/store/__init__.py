"""State that survives a restart: one SQLite file per farm (``work_dir/farm.db``)."""
from .db import SCHEMA_VERSION, FarmStore, StoreError, StoreIdentity, fresh_store, identity_of

__all__ = ["SCHEMA_VERSION", "FarmStore", "StoreError", "StoreIdentity", "fresh_store", "identity_of"]
