"""argparse `type=` converters for the command lines (run, view, study, bench, render).

Each turns one command-line string into a value or raises `argparse.ArgumentTypeError`
with a message naming what it accepts; argparse then ends with exit code 2.
"""
from __future__ import annotations

import argparse

from .config import ARCHS, PRECISIONS, ConfigError, coerce, key_values


def _fail(err: Exception):
    raise argparse.ArgumentTypeError(str(err)) from None


def arch(text: str) -> str:
    if text not in ARCHS:
        raise argparse.ArgumentTypeError(f"unknown arch {text!r}; choose one of "
                                         f"{', '.join(ARCHS)}")
    return text


def precision(text: str) -> str:
    if text not in PRECISIONS:
        raise argparse.ArgumentTypeError(f"unknown precision {text!r}; choose "
                                         f"{' or '.join(PRECISIONS)}")
    return text


def on_off(text: str) -> bool:
    """on/off, true/false, yes/no, 1/0."""
    t = text.strip().lower()
    t = {"on": "true", "off": "false"}.get(t, t)
    try:
        return coerce("value", t, bool)
    except ConfigError:
        raise argparse.ArgumentTypeError(f"expects on or off, got {text!r}") from None


def size(text: str) -> tuple[int, int]:
    """'960x540' -> (960, 540)."""
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expects WIDTHxHEIGHT (e.g. 960x540), "
                                         f"got {text!r}") from None
    if w < 16 or h < 16:
        raise argparse.ArgumentTypeError(f"frame {w}x{h} is too small (at least 16x16)")
    return w, h


def comma_list(kind=str):
    """A converter for 'a,b,c' -> (kind(a), kind(b), kind(c))."""
    def convert(text: str) -> tuple:
        vals = [t.strip() for t in text.split(",") if t.strip()]
        if not vals:
            raise argparse.ArgumentTypeError(f"expects a comma list, got {text!r}")
        try:
            return tuple(kind(v) for v in vals)
        except (ValueError, argparse.ArgumentTypeError) as err:
            _fail(err)
    convert.__name__ = f"comma list of {getattr(kind, '__name__', 'values')}"
    return convert


def key_value(text: str) -> dict:
    """'KEY=VALUE' (or several, separated by spaces) -> {KEY: VALUE}."""
    try:
        return key_values(text)
    except ConfigError as err:
        _fail(err)


def positive_int(text: str) -> int:
    """A whole number >= 1 (worker, thread, step and repeat counts)."""
    try:
        v = int(text)
    except ValueError:
        v = 0
    if v < 1:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number >= 1")
    return v


def particle_number(text: str) -> float:
    """A particle number, written as a float (1e4) or an integer; at least 1."""
    try:
        v = float(text)
    except ValueError:
        v = 0.0
    if not v >= 1.0:
        raise argparse.ArgumentTypeError(f"{text!r} is not a particle number (>= 1, e.g. 1e4)")
    return v


def one_of(kind: str, valid):
    """A converter accepting only the words `valid`."""
    def convert(text: str) -> str:
        if text not in valid:
            raise argparse.ArgumentTypeError(f"unknown {kind} {text!r}; choose one of "
                                             f"{', '.join(valid)}")
        return text
    convert.__name__ = kind
    return convert


def comma_text(kind):
    """`comma_list(kind)` that gives back the checked list as its comma-separated text (for
    options passed on to worker processes as they are)."""
    check = comma_list(kind)

    def convert(text: str) -> str:
        check(text)
        return ",".join(t.strip() for t in text.split(",") if t.strip())
    convert.__name__ = f"comma list of {getattr(kind, '__name__', 'values')}"
    return convert
