"""Command-line argument types shared by the headless entry points
(sunlit.batch inside Blender, sunlit.farm.local outside it): no bpy here."""

import argparse


def frame_range(text):
    """'A-B' or 'A' -> (A, B), inclusive, A <= B (Blender's frame numbers)."""
    first, _, last = text.partition("-")
    try:
        first, last = int(first), int(last) if last else int(first)
    except ValueError:
        raise argparse.ArgumentTypeError("%r is not A-B or A (frame numbers)" % text) from None
    if last < first:
        raise argparse.ArgumentTypeError("%r: the last frame is before the first" % text)
    return first, last


def positive_int(text):
    """A whole number >= 1 (samples, tiles)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError("%r is not a whole number" % text) from None
    if value < 1:
        raise argparse.ArgumentTypeError("%s: at least 1" % text)
    return value
