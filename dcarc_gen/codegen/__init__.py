"""Stage 3, code generation: the C printer over CasADi's instruction list, the
Jinja rendering of every emitted file, writing the folder (a manifest of what
dcarc-gen owns, a crash-safe swap), and building (host and Cortex-M)."""

from dcarc_gen.codegen.folder import CodegenError, write_folder
from dcarc_gen.codegen.render import CConfig, generate, render

__all__ = ["CConfig", "CodegenError", "generate", "render", "write_folder"]
