"""Command-line options from a settings dataclass (collection and both training scripts)."""

from __future__ import annotations

import argparse
from dataclasses import fields


def parse_settings(cls, argv: list[str] | None, description: str):
    """A dataclass of settings from ``--field-name value`` command-line options."""
    parser = argparse.ArgumentParser(description=description)
    for f in fields(cls):
        kind = type(f.default)
        if kind is bool:
            parser.add_argument(f"--{f.name.replace('_', '-')}", type=_bool, default=f.default)
        else:
            parser.add_argument(f"--{f.name.replace('_', '-')}", type=kind, default=f.default)
    return cls(**vars(parser.parse_args(argv)))


def _bool(text: str) -> bool:
    if text.lower() in ("1", "true", "yes"):
        return True
    if text.lower() in ("0", "false", "no"):
        return False
    raise argparse.ArgumentTypeError(f"expected true/false, got {text!r}")
