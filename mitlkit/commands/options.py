"""Argument types and choices shared by the subcommands (kept light: building the parser must not
import numpy, lark or the compiler)."""
from __future__ import annotations

import argparse

from ..exporters import EXTENSIONS, FORMATS

__all__ = ["input_file", "FORMATS", "EXTENSIONS"]


def input_file(text: str) -> str:
    """An argparse `type` for input files: an empty name is a usage error, not "." (a directory)."""
    if not text:
        raise argparse.ArgumentTypeError("an empty file name; give the path of a JSON or TOML file")
    return text
