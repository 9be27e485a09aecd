"""How compiled code is made: numba on first use (`jit`), its on-disk cache keyed by the
digest of the compiled sources (`cache`, `sources`), and the ahead-of-time builds installed
with the package (`precompiled`). Imports nothing else of frog_env (docs/architecture.md)."""
