"""The words of the sun panel's read-outs (sun/panel.py): each verdict of the analysis as
a short phrase, and lines wrapped to the panel's width. No bpy: panel.py
draws them, tests/py checks them.

The verdicts are the library's sunlit_verdict (sunlit_analyze.h), named by
sunlit_verdict_name and mapped by native.VERDICTS ("unknown" for a value
this add-on does not know); the thresholds are the paper's (section 3) on
the dynamic range with values under 1 cd/m^2 floored to 1.
"""

# Every verdict the analysis can give, in words short enough for one row of
# the Properties editor at its default width (VERDICT_CHARS).
VERDICT_WORDS = {
    "low_range": "Range too low: clipped or no sun",       # floored range < 1e5
    "partly_cloudy": "Range of a partly cloudy sky",        # >= 1e5
    "visible_sun": "Range of a visible sun",                # >= 1e6, or a real solar peak
    "needs_calibration": "Not judged: no absolute scale",   # nits_per_unit only assumed
    "unknown": "Verdict unknown to this add-on",            # a library newer than the add-on
}
VERDICT_CHARS = 34
NOT_ANALYSED = "Not analysed yet"


def verdict_words(name):
    """The phrase for a verdict name ('' before any analysis); a name not
    in the table (never, while the table follows sunlit_analyze.h) is shown with
    spaces for its underscores rather than hidden."""
    if not name:
        return NOT_ANALYSED
    return VERDICT_WORDS.get(name, name.replace("_", " ").capitalize())


def words(name):
    """An identifier of the analysis (scene kind, mode) as words:
    'daylight_sun' -> 'Daylight sun'."""
    return name.replace("_", " ").capitalize()


# Average advance of a character of Blender's interface font (11 points) at
# UI scale 1, in pixels, and what a row of a box in a sub-panel takes
# besides its text (margins, indents, the icon column), calibrated on the
# default-width screenshot docs/screenshots/sun-panel-compensate.png (3.4.1,
# UI scale 1.04, a 303 px region): rows of about 39 characters of the
# warnings were cut, rows of 38 were not; these give 38 there.
CHAR_PX = 6.0
ROW_MARGIN_PX = 60.0
# The Properties editor's main region at Blender's factory layout in a
# 1920 x 1080 window: 303 px (its area 333 px, less the 30 px navigation
# bar), measured in 3.4.1 under Xvfb. Used when a caller has no region.
DEFAULT_REGION_PX = 303


def chars_per_line(region_width_px, ui_scale):
    """How many characters of label text fit on one row of a panel in a
    region `region_width_px` wide at `ui_scale` (at least 16)."""
    scale = ui_scale if ui_scale > 0 else 1.0  # also for NaN: not > 0
    return max(16, int((region_width_px - ROW_MARGIN_PX * scale) / (CHAR_PX * scale)))


def wrap(text, width):
    """`text` in lines of at most `width` characters, broken at spaces (a
    word longer than a line is cut); [''] for an empty text."""
    lines, line = [], ""
    for word in text.split():
        while len(word) > width:
            if line:
                lines.append(line)
                line = ""
            lines.append(word[:width])
            word = word[width:]
        if not line:
            line = word
        elif len(line) + 1 + len(word) <= width:
            line += " " + word
        else:
            lines.append(line)
            line = word
    if line or not lines:
        lines.append(line)
    return lines
