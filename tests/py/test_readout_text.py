"""The sun panel's words (addon/sunlit/readout_text.py) without Blender:
every verdict the library can give (each SUNLIT_VERDICT_ of the public
headers, each name sunlit_verdict_name returns, each value
native.VERDICTS maps) has a phrase that fits one row of the Properties
editor at its default width, and wrap() keeps every word, in order,
within the width."""

import glob
import math
import os
import re
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "addon"))
from sunlit import native, readout_text  # noqa: E402

HEADERS = sorted(glob.glob(os.path.join(HERE, "..", "..", "native", "include", "sunlit*.h")))
# UI scale under Xvfb at its 75 dpi (the screenshots of docs/addon.md).
XVFB_UI_SCALE = 1.0416666


def header_verdicts():
    text = ""
    for header in HEADERS:
        with open(header) as f:
            text += f.read()
    return {name.lower(): int(value)
            for name, value in re.findall(r"SUNLIT_VERDICT_(\w+) = (\d+)", text)}


def test_every_header_verdict_has_words():
    verdicts = header_verdicts()
    assert verdicts, "no SUNLIT_VERDICT_ in the public headers"
    missing = sorted(set(verdicts) - set(readout_text.VERDICT_WORDS))
    assert not missing


def test_every_library_and_binding_verdict_has_words():
    lib = native.library()
    for value in header_verdicts().values():
        name = lib.sunlit_verdict_name(value).decode()
        assert name in readout_text.VERDICT_WORDS, (value, name)
        assert native.VERDICTS[value] == name
    # A value the add-on does not know reads "unknown" (native.py), which has words too.
    assert "unknown" in readout_text.VERDICT_WORDS
    for name in native.VERDICTS.values():
        assert readout_text.verdict_words(name) != name


def test_phrases_fit_one_row_at_the_default_width():
    fits = readout_text.chars_per_line(readout_text.DEFAULT_REGION_PX, XVFB_UI_SCALE)
    for name, phrase in readout_text.VERDICT_WORDS.items():
        assert 0 < len(phrase) <= readout_text.VERDICT_CHARS <= fits, (name, phrase, fits)
        assert "_" not in phrase, phrase


def test_no_analysis_and_unlisted_names():
    assert readout_text.verdict_words("") == readout_text.NOT_ANALYSED
    assert readout_text.verdict_words("some_new_verdict") == "Some new verdict"
    assert readout_text.words("daylight_sun") == "Daylight sun"


def test_chars_per_line():
    assert readout_text.chars_per_line(readout_text.DEFAULT_REGION_PX, XVFB_UI_SCALE) == 38
    wide = readout_text.chars_per_line(900, 1.0)
    assert wide > 2 * readout_text.chars_per_line(303, 1.0)
    # Twice the scale, about half the characters.
    assert readout_text.chars_per_line(606, 2.0) == readout_text.chars_per_line(303, 1.0)
    # A region narrower than its margins, a scale of 0 or NaN: still a usable width.
    assert readout_text.chars_per_line(10, 1.0) == 16
    assert readout_text.chars_per_line(303, 0.0) == readout_text.chars_per_line(303, 1.0)
    assert readout_text.chars_per_line(303, math.nan) == readout_text.chars_per_line(303, 1.0)


@pytest.mark.parametrize("width", [16, 38, 80])
def test_wrap_keeps_words_within_width(width):
    text = ("sun_underestimated: the sources give less light than the IES clear sky would at "
            "the sun's elevation (under 90% of its sun:sky ratio; 1 without a sun)")
    lines = readout_text.wrap(text, width)
    assert all(0 < len(line) <= width for line in lines)
    # Every character in order; broken only at spaces where each word fits a line.
    assert "".join(" ".join(lines).split()) == "".join(text.split())
    if width >= max(len(word) for word in text.split()):
        assert " ".join(lines).split() == text.split()


def test_wrap_edges():
    assert readout_text.wrap("", 20) == [""]
    assert readout_text.wrap("   ", 20) == [""]
    # A word longer than a line is cut, nothing lost.
    lines = readout_text.wrap("a " + "x" * 45 + " b", 20)
    assert all(len(line) <= 20 for line in lines)
    assert "".join(lines).replace(" ", "") == "a" + "x" * 45 + "b"
