"""The solar module through the ctypes binding and the CLI.

The NREL SPA report's worked example (Reda & Andreas 2004, NREL/TP-560-34302,
table A5.1), ISO 8601 input in its three forms (string, aware datetime,
dict), the table of places, polar days, and one `sunlit sunpos --json` run
compared with the same published case.
"""

import datetime
import json
import os
import subprocess
import sys

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "addon"))
from sunlit import native  # noqa: E402

# The report's example site and atmosphere, and its results.
SITE = dict(elevation_m=1830.14, pressure_mbar=820.0, temperature_c=11.0,
            delta_t_s=67.0)
LATITUDE, LONGITUDE = 39.742476, -105.1786
PUBLISHED_ZENITH, PUBLISHED_AZIMUTH = 50.11162, 194.34024


def test_published_case_from_string_datetime_and_dict():
    by_text = native.sun_position("2003-10-17T12:30:30-07:00", LATITUDE,
                                  LONGITUDE, **SITE)
    assert by_text["zenith_deg"] == pytest.approx(PUBLISHED_ZENITH, abs=1e-5)
    assert by_text["azimuth_deg"] == pytest.approx(PUBLISHED_AZIMUTH, abs=1e-5)
    assert by_text["elevation_deg"] == pytest.approx(90 - PUBLISHED_ZENITH,
                                                     abs=1e-5)
    assert by_text["julian_day"] == pytest.approx(2452930.312847, abs=1e-6)
    zone = datetime.timezone(datetime.timedelta(hours=-7))
    aware = datetime.datetime(2003, 10, 17, 12, 30, 30, tzinfo=zone)
    by_datetime = native.sun_position(aware, LATITUDE, LONGITUDE, **SITE)
    assert by_datetime["zenith_deg"] == pytest.approx(by_text["zenith_deg"],
                                                      abs=1e-12)
    utc = dict(year=2003, month=10, day=17, hour=19, minute=30, second=30.0)
    by_dict = native.sun_position(utc, LATITUDE, LONGITUDE, **SITE)
    assert by_dict["azimuth_deg"] == pytest.approx(by_text["azimuth_deg"],
                                                   abs=1e-9)
    with pytest.raises(ValueError):
        native.sun_position(datetime.datetime(2003, 10, 17, 12), 0, 0)
    with pytest.raises(TypeError):
        native.sun_position(aware, 0, 0, colour=1)


def test_published_rise_and_transit():
    day = native.sun_day("2003-10-17T00:00:00-07:00", LATITUDE, LONGITUDE,
                         **SITE)
    assert day["kind"] == "normal"
    # 06:12:43 and 11:46:04 local, printed with the seconds cut.
    assert 6 + 12 / 60 + 43 / 3600 <= day["sunrise_hours"] < 6 + 12 / 60 + 44 / 3600
    assert 11 + 46 / 60 + 4 / 3600 <= day["transit_hours"] < 11 + 46 / 60 + 5 / 3600


def test_invalid_input_raises_with_a_message():
    with pytest.raises(native.SunlitError) as error:
        native.sun_position("2003-10-17T12:30:30", 0, 0)
    assert "UTC offset" in str(error.value)
    with pytest.raises(native.SunlitError) as error:
        native.sun_position("2100-02-29T12:00Z", 0, 0)
    assert "leap" in str(error.value)
    with pytest.raises(native.SunlitError) as error:
        native.sun_position("2003-10-17T12:30Z", 95.0, 0)
    assert error.value.status == "SUNLIT_ERROR_INVALID_ARGUMENT"
    assert "latitude" in str(error.value)


def test_parse_format_and_julian_day_round_trip():
    parsed = native.parse_datetime("2024-02-29T06:00:12.125+05:45")
    assert parsed["day"] == 29 and parsed["utc_offset_hours"] == 5.75
    assert parsed["second"] == pytest.approx(12.125)
    assert native.format_datetime(parsed, 3) == "2024-02-29T06:00:12.125+05:45"
    jd = native.julian_day("2000-01-01T12:00:00Z")
    assert jd == 2451545.0
    back = native.datetime_from_julian_day(jd + 0.25, 5.5)
    assert (back["year"], back["month"], back["day"], back["hour"],
            back["minute"]) == (2000, 1, 1, 23, 30)


def test_locations():
    places = native.locations()
    assert len(places) >= 40
    names = {p["name"] for p in places}
    for required in ("Washington, D.C.", "Moscow", "Tokyo", "Sydney",
                     "Reykjavik", "Singapore", "Nairobi", "Cape Town",
                     "Buenos Aires", "Longyearbyen"):
        assert required in names
    assert native.find_location("washington dc")["name"] == "Washington, D.C."
    assert native.find_location("MCMURDO")["latitude_deg"] < -77
    with pytest.raises(native.SunlitError):
        native.find_location("Atlantis")
    # Each place's sun at apparent solar noon of the March equinox stands at
    # about its latitude from the zenith (declination ~0 that day; the
    # equation of time is about -7.5 min, so noon comes 7.5 min late).
    for place in places:
        noon_ut = 12.0 - place["longitude_deg"] / 15.0 + 7.5 / 60.0
        minutes = int(round(noon_ut * 60)) % 1440
        when = dict(year=2024, month=3, day=20, hour=minutes // 60,
                    minute=minutes % 60)
        sun = native.sun_position(when, place["latitude_deg"],
                                  place["longitude_deg"])
        assert sun["zenith_deg"] == pytest.approx(abs(place["latitude_deg"]),
                                                  abs=0.8), place["name"]


def test_polar_day_and_night():
    svalbard = native.find_location("Longyearbyen")
    args = (svalbard["latitude_deg"], svalbard["longitude_deg"])
    assert native.sun_day("2024-06-21T00:00+01:00", *args)["kind"] == "polar_day"
    december = native.sun_day("2024-12-21T00:00+01:00", *args)
    assert december["kind"] == "polar_night"
    assert december["sunrise_hours"] is None and december["sunset_hours"] is None


def _cli():
    explicit = os.environ.get("SUNLIT_CLI")
    if explicit:
        return explicit
    return os.path.join(os.path.dirname(__file__), "..", "..", "build", "sunlit")


def test_cli_json_matches_the_published_case():
    result = subprocess.run(
        [_cli(), "sunpos", "--lat", str(LATITUDE), "--lon", str(LONGITUDE),
         "--elevation", "1830.14", "--pressure", "820", "--temperature", "11",
         "--delta-t", "67", "--time", "2003-10-17T12:30:30-07:00", "--json"],
        capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout.strip().splitlines()[-1])
    assert report["zenith_deg"] == pytest.approx(PUBLISHED_ZENITH, abs=1e-5)
    assert report["azimuth_deg"] == pytest.approx(PUBLISHED_AZIMUTH, abs=1e-5)
    assert report["elevation_deg"] == pytest.approx(90 - PUBLISHED_ZENITH,
                                                    abs=1e-5)
    assert report["sunrise"] == "2003-10-17T06:12:43-07:00"
    assert report["transit"].startswith("2003-10-17T11:46:0")
    assert report["sunset"].startswith("2003-10-17T17:18:")
    assert report["equation_of_time_min"] == pytest.approx(14.6415, abs=1e-3)
    # A usage error: exit status 2 and a message, nothing on stdout.
    bad = subprocess.run([_cli(), "sunpos", "--lat", "1", "--lon", "2",
                          "--time", "2003-10-17T12:30:30"],
                         capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and "UTC offset" in bad.stderr
    assert bad.stdout == ""
    listed = subprocess.run([_cli(), "sunpos", "--list-locations", "--json"],
                            capture_output=True, text=True, timeout=60)
    assert listed.returncode == 0
    rows = [json.loads(line) for line in listed.stdout.splitlines()]
    assert len(rows) == len(native.locations())
