"""Argument types and choices shared by the subcommands (kept light: building the parser must not
import numpy, lark or the compiler)."""
from __future__ import annotations

import argparse

from ..exporters import EXTENSIONS, FORMATS

__all__ = ["input_file", "add_executor_options", "FORMATS", "EXTENSIONS"]


def input_file(text: str) -> str:
    """An argparse `type` for input files: an empty name is a usage error, not "." (a directory)."""
    if not text:
        raise argparse.ArgumentTypeError("an empty file name; give the path of a JSON or TOML file")
    return text


def add_executor_options(p: argparse.ArgumentParser) -> None:
    """`--jobs N` and `--executor WHERE`: where a command's per-agent tasks run (`mitlkit.executor.make_executor`)."""
    p.add_argument("--jobs", type=int, metavar="N", default=None,
                   help="worker processes for the per-agent tasks (default: the machine's cores)")
    p.add_argument("--executor", metavar="WHERE", default=None,
                   help="processes (default), serial, or dask://HOST:PORT (a Dask scheduler; extra mitlkit[dask])")
