"""Validation outside the package: the MoorDyn cross-check (:mod:`validation.crosscheck`)
and the paper-reproduction report (``python validation/paper.py``). Importable from the
repository root (pytest puts it on ``sys.path``, see pyproject.toml)."""
