"""Local time in IANA zones (module tz) against Python's zoneinfo, which
reads the same tz database (Debian's tzdata) with its own code.

Zones on both hemispheres, with and without daylight saving, half- and
quarter-hour offsets; instants on both sides of the transitions, the
transition second itself, the repeated and the skipped hour, years before
the first and after the last transition listed in the file (the footer's
POSIX rule), and the places table's zone names.
"""

import datetime as dt
import os
import sys
from zoneinfo import ZoneInfo, available_timezones

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "addon"))
from sunlit import native  # noqa: E402

ZONES = ["Europe/Berlin", "America/New_York", "Australia/Sydney",
         "Asia/Kolkata", "Asia/Kathmandu", "America/Sao_Paulo",
         "Pacific/Auckland", "Europe/London", "Asia/Tokyo",
         "America/Santiago", "Asia/Tehran", "Africa/Casablanca",
         "America/Nuuk", "Europe/Dublin", "Australia/Lord_Howe",
         "Antarctica/Troll", "UTC"]
UTC = dt.timezone.utc


def _offset_hours(zone, instant):
    return instant.astimezone(ZoneInfo(zone)).utcoffset().total_seconds() / 3600


def _transitions(zone, year):
    """Instants (UTC) where the offset changes during `year`, by bisection
    on zoneinfo's answer (to the second)."""
    z = ZoneInfo(zone)
    start = dt.datetime(year, 1, 1, tzinfo=UTC)
    found = []
    step = dt.timedelta(hours=6)
    t = start
    while t.year == year:
        a, b = t, t + step
        if a.astimezone(z).utcoffset() != b.astimezone(z).utcoffset():
            while (b - a).total_seconds() > 1:
                m = a + (b - a) / 2
                if m.astimezone(z).utcoffset() == a.astimezone(z).utcoffset():
                    a = m
                else:
                    b = m
            found.append(b.replace(microsecond=0))
        t = b if b > t + step else t + step
    return found


@pytest.mark.parametrize("zone", ZONES)
def test_offsets_at_instants_match_zoneinfo(zone):
    if zone not in available_timezones():
        pytest.skip("zone not in this tzdata")
    checked = 0
    for year in (1975, 2000, 2024, 2026, 2031, 2045, 2090):
        # Every ~5 days of the year, and each side of each transition.
        instants = [dt.datetime(year, 1, 1, 3, 7, tzinfo=UTC)
                    + dt.timedelta(days=5.3 * k) for k in range(69)]
        for t in _transitions(zone, year):
            instants += [t - dt.timedelta(seconds=1), t,
                         t + dt.timedelta(seconds=1),
                         t - dt.timedelta(hours=1), t + dt.timedelta(hours=1)]
        for t in instants:
            got = native.time_zone_offset_at(zone, t.timestamp())
            assert got["utc_offset_hours"] == pytest.approx(
                _offset_hours(zone, t), abs=1e-9), (zone, t.isoformat())
            expected_dst = bool(t.astimezone(ZoneInfo(zone)).dst())
            # zoneinfo's dst() is guessed for footer-only years in a few
            # zones (negative DST, Dublin); compare where it is defined.
            if zone != "Europe/Dublin":
                assert got["is_dst"] == expected_dst, (zone, t.isoformat())
            checked += 1
    assert checked > 400


@pytest.mark.parametrize("zone", ZONES)
def test_local_clock_times_match_zoneinfo_fold_0(zone):
    """Local -> offset, the repeated and skipped hours as zoneinfo reads
    them with fold=0 (the offset before the transition)."""
    if zone not in available_timezones():
        pytest.skip("zone not in this tzdata")
    z = ZoneInfo(zone)
    for year in (2000, 2024, 2026, 2040):
        locals_ = [dt.datetime(year, m, d, h, 30)
                   for m in range(1, 13) for d in (1, 15) for h in (0, 12)]
        for t in _transitions(zone, year):
            before = t.astimezone(z).utcoffset()
            after = (t + dt.timedelta(seconds=1)).astimezone(z).utcoffset()
            wall_before = (t.replace(tzinfo=None) + before)
            wall_after = (t.replace(tzinfo=None) + after)
            for wall in (wall_before, wall_after):
                for delta in (-3600, -1800, -1, 0, 1, 1800, 3600):
                    locals_.append(wall + dt.timedelta(seconds=delta))
        for wall in locals_:
            got = native.time_zone_localize(zone, wall.year, wall.month,
                                            wall.day, wall.hour, wall.minute,
                                            wall.second)
            aware = wall.replace(tzinfo=z, fold=0)
            expected = aware.utcoffset().total_seconds() / 3600
            assert got["utc_offset_hours"] == pytest.approx(expected, abs=1e-9), (
                zone, wall.isoformat(), got)
            # The kind: repeated when fold=1 gives another offset and the
            # wall time round-trips; skipped when it does not round-trip.
            other = wall.replace(tzinfo=z, fold=1).utcoffset()
            round_trip = aware.astimezone(UTC).astimezone(z).replace(
                tzinfo=None) == wall
            if not round_trip:
                assert got["kind"] == "skipped", (zone, wall.isoformat())
            elif other != aware.utcoffset():
                assert got["kind"] == "repeated", (zone, wall.isoformat())
            else:
                assert got["kind"] == "unique", (zone, wall.isoformat())


def test_berlin_in_june_is_plus_two():
    got = native.time_zone_localize("Europe/Berlin", 2025, 6, 21, 13, 30)
    assert got["utc_offset_hours"] == 2.0
    assert got["is_dst"] and got["abbreviation"] == "CEST"
    winter = native.time_zone_localize("Europe/Berlin", 2025, 1, 21, 13, 30)
    assert winter["utc_offset_hours"] == 1.0 and winter["abbreviation"] == "CET"


def test_places_carry_zone_names():
    places = native.locations()
    assert all(p["time_zone"] for p in places)
    for p in places:
        ZoneInfo(p["time_zone"])  # a real zone
        # The table's standard offset is the zone's in January or July
        # (whichever is standard there).
        offsets = {_offset_hours(p["time_zone"], dt.datetime(2025, m, 15, 12, tzinfo=UTC))
                   for m in (1, 7)}
        assert p["utc_offset_hours"] in offsets or p["name"].startswith(
            ("Casablanca",)), p
    assert native.find_location("Berlin")["time_zone"] == "Europe/Berlin"


def test_bad_zone_names_and_tzdir(tmp_path, monkeypatch):
    for bad in ["", "../etc/passwd", "/etc/passwd", "Europe//Berlin",
                "Nowhere/Atlantis", "Europe/Berlin\n"]:
        with pytest.raises(native.SunlitError):
            native.time_zone_offset_at(bad, 0.0)
    # TZDIR: a directory holding a copy of one zone, and a damaged file.
    source = "/usr/share/zoneinfo/Asia/Tokyo"
    (tmp_path / "Asia").mkdir()
    (tmp_path / "Asia" / "Tokyo").write_bytes(open(source, "rb").read())
    (tmp_path / "Broken").write_bytes(b"TZif2" + b"\0" * 20)
    monkeypatch.setenv("TZDIR", str(tmp_path))
    assert native.time_zone_offset_at("Asia/Tokyo", 0.0)["utc_offset_hours"] == 9.0
    with pytest.raises(native.SunlitError):
        native.time_zone_offset_at("Europe/Berlin", 0.0)
    with pytest.raises(native.SunlitError) as error:
        native.time_zone_offset_at("Broken", 0.0)
    assert "Broken" in str(error.value)


def _tzif_block(version, times, indices, types, chars, time_bytes):
    import struct
    header = b"TZif" + version + b"\0" * 15 + struct.pack(
        ">6l", 0, 0, 0, len(times), len(types), len(chars))
    body = b"".join(t.to_bytes(time_bytes, "big", signed=True) for t in times)
    body += bytes(indices)
    body += b"".join(struct.pack(">lBB", off, dst, idx) for off, dst, idx in types)
    return header + body + chars


def test_version_1_and_footer_only_files(tmp_path, monkeypatch):
    """A version-1 file (32-bit data only) and a 'slim' version-2 file
    holding nothing but its POSIX rule read as zoneinfo reads Berlin."""
    data = open("/usr/share/zoneinfo/Europe/Berlin", "rb").read()
    import struct
    counts = struct.unpack(">6l", data[20:44])
    isut, isstd, leap, timecnt, typecnt, charcnt = counts
    v1_size = (44 + timecnt * 5 + typecnt * 6 + charcnt + leap * 8 + isstd
               + isut)
    v1 = bytearray(data[:v1_size])
    v1[4] = 0
    (tmp_path / "V1").write_bytes(bytes(v1))
    slim = (_tzif_block(b"2", [], [], [(3600, 0, 0)], b"CET\0", 4)
            + _tzif_block(b"2", [], [], [(3600, 0, 0)], b"CET\0", 8)
            + b"\nCET-1CEST,M3.5.0,M10.5.0/3\n")
    (tmp_path / "Slim").write_bytes(slim)
    monkeypatch.setenv("TZDIR", str(tmp_path))
    for year in (1995, 2010, 2030):
        for t in _transitions("Europe/Berlin", year):
            for delta in (-1, 0, 3600):
                instant = t + dt.timedelta(seconds=delta)
                expected = _offset_hours("Europe/Berlin", instant)
                # The rule holds from 1996 (the EU's last Sunday of October).
                if year >= 1996:
                    slim_got = native.time_zone_offset_at("Slim",
                                                          instant.timestamp())
                    assert slim_got["utc_offset_hours"] == expected
                if year < 2037:
                    v1_got = native.time_zone_offset_at("V1", instant.timestamp())
                    assert v1_got["utc_offset_hours"] == expected
