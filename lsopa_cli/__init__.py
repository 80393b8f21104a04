"""lsopa: transition motion between two motion-capture clips (GPDM + LSOPA, Li et al. 2019)."""

# The one place the version is written (pyproject.toml reads it; every artifact records it as
# tool_version). Bump it whenever outputs change, with a CHANGELOG.md entry.
__version__ = "0.3.16"

# Importing the package changes nothing in the process: the `lsopa` command pins BLAS to one
# thread itself, before numpy loads (lsopa_cli/blas.py says why and how a library user does it).
