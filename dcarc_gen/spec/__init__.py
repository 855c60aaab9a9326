"""Stage 1, the spec: YAML with line numbers, the pydantic schema, the whitelist
expression parser and the scenario schema."""

from dcarc_gen.spec.schema import (
    Spec,
    json_schema,
    load_spec,
    load_spec_text,
    source_map,
    spec_from_data,
)

__all__ = ["Spec", "json_schema", "load_spec", "load_spec_text", "source_map", "spec_from_data"]
