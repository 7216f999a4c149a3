"""Write docs/case-keys.md from wavegrity.cases.SCHEMA (run from anywhere: python docs/make_case_keys.py).

tests/test_api.py checks that the page in the repository is what this script writes.
"""

from __future__ import annotations

import sys
from pathlib import Path

from wavegrity.cases import REQUIRED, SCHEMA

PAGE = Path(__file__).resolve().parent / "case-keys.md"
CHECKS = {"positive": "> 0", "non-negative": ">= 0", "finite": "finite"}


def _default(value) -> str:
    if value is REQUIRED:
        return "required"
    if value is None:
        return "—"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"' if value else '""'
    return f"{value:g}" if isinstance(value, float) else str(value)


def _type(kind, check) -> str:
    name = {str: "string", float: "float", int: "integer", bool: "boolean"}.get(kind, kind.__name__)
    if isinstance(check, tuple):
        return name + ": " + ", ".join(f'"{c}"' for c in check)
    if check in CHECKS:
        return f"{name}, {CHECKS[check]}"
    return name


def markdown() -> str:
    """The page: one table per section, one row per key (type, default, unit, meaning)."""
    lines = [
        "# Case-file keys",
        "",
        "Every key a case file (TOML) may hold, section by section, generated from",
        "`wavegrity.cases.SCHEMA` by `docs/make_case_keys.py` (a test checks that this page",
        'matches the schema). SI units; "—": optional, no default (computed or unused);',
        '"required": must be given. Any key can be overridden from the command line with',
        '`--set section.key=value` or in Python with `wavegrity.load_case(path, {"section.key": value})`;',
        "a key that does not apply to the case's system (`[mechanism]` and `[ties]` outside the",
        "tensegrity, `[mooring]` outside the heaving float, per-generator `pto` keys outside the",
        "tensegrity, `[pto]` for the free float) is refused with an error naming the system.",
        "",
    ]
    for section, keys in SCHEMA.items():
        lines += [f"## [{section}]", "", "| key | type | default | unit | meaning |", "|---|---|---|---|---|"]
        for key, (kind, default, check, unit, help_text) in keys.items():
            text = help_text.replace("|", "\\|")
            lines.append(f"| `{key}` | {_type(kind, check)} | {_default(default)} | {unit or '—'} | {text} |")
        lines.append("")
    return "\n".join(lines)


if __name__ == "__main__":
    PAGE.write_text(markdown())
    print(f"wrote {PAGE}", file=sys.stderr)
