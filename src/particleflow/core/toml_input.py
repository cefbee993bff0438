"""Reading case and study files: every way a file can be unreadable ends as a CaseError."""

from __future__ import annotations

import tomllib
from pathlib import Path

from .errors import CaseError


def read_text(path: str | Path, what: str, where: str = "") -> str:
    """The UTF-8 text of ``path``; a missing, unreadable or non-UTF-8 file is a CaseError."""
    path = Path(path)
    try:
        return path.read_text(encoding="utf-8")
    except UnicodeDecodeError as error:
        raise CaseError(where, f"{what} {path} is not UTF-8 text (byte {error.start}: "
                               f"{error.reason})") from None
    except OSError as error:
        raise CaseError(where, f"cannot read {what} {path}: {error.strerror or error}") from None


def parse_toml(text: str, source: str) -> dict:
    """TOML to a dict; a syntax error, nesting too deep for the parser, or an integer too long
    to convert is a CaseError naming the file."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise CaseError("", f"{source} is not valid TOML: {error}") from None
    except RecursionError:
        raise CaseError("", f"{source} nests tables or arrays too deeply to read") from None
    except ValueError as error:  # e.g. an integer of thousands of digits
        raise CaseError("", f"{source} holds a value that cannot be read: {error}") from None
