"""One-line descriptions of PyYAML errors, for the messages of every file this package reads
(system files, missions, params files; message_yaml words its own as "line L, column C")."""

from __future__ import annotations

import yaml


def yaml_problem(error: yaml.YAMLError) -> tuple[str, str]:
    """(``line``, ``column``) as ``":L:C"`` (``""`` if PyYAML gives no mark), and the problem
    in one line, e.g. ``(":3:7", "expected ',' or ']', but got '<stream end>'")``."""
    mark = getattr(error, "problem_mark", None)
    where = f":{mark.line + 1}:{mark.column + 1}" if mark is not None else ""
    problem = getattr(error, "problem", None) or str(error).splitlines()[0]
    return where, problem
