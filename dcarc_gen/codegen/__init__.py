"""Stage 3, code generation: the C printer over CasADi's instruction list, the
Jinja rendering of every emitted file, and building (host and Cortex-M)."""

from dcarc_gen.codegen.render import (
    CConfig,
    CodegenError,
    generate,
    render,
    write_folder,
)

__all__ = ["CConfig", "CodegenError", "generate", "render", "write_folder"]
