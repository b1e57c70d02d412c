# `pip install -e '.[dev]' && pre-commit install`: ruff lints and checks the format before each commit (the same
# version and rules as .ci/run, from pyproject.toml).
repos:
  - repo: local
    hooks:
      - id: ruff-check
        name: ruff check
        entry: ruff check
        language: system
        types: [python]
      - id: ruff-format
        name: ruff format --check
        entry: ruff format --check
        language: system
        types: [python]
