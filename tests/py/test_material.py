"""Materials through the Python binding: the struct mirrors match the
library (a wrong layout would scramble fields and fail these values), the
tracer's conventions (wo given, wi sampled), the table's conversion from
pi f_r, and errors."""

import math
import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "addon"))
from sunlit import native  # noqa: E402


def direction(theta_deg, phi_deg=0.0):
    t, p = math.radians(theta_deg), math.radians(phi_deg)
    return [math.sin(t) * math.cos(p), math.sin(t) * math.sin(p), math.cos(t)]


def test_lambert_value_and_sampling():
    with native.Material("lambert", color_rgb=(0.5, 0.25, 1.0)) as m:
        wo, wi = direction(30), direction(60, 90)
        value = m.evaluate(wo, wi)
        assert value == pytest.approx(np.array([0.5, 0.25, 1.0]) * 0.5 / math.pi,
                                      rel=1e-6)
        s = m.sample(wo, 0.3, 0.7, 0.5)
        assert s["flags"] == native.MATERIAL_REFLECTION
        assert s["weight"] == pytest.approx([0.5, 0.25, 1.0], rel=1e-6)
        assert s["pdf_w"] == pytest.approx(s["wi"][2] / math.pi, rel=1e-5)
        assert m.pdf(wo, s["wi"]) == pytest.approx(s["pdf_w"], rel=1e-5)


def test_glass_chrome_and_emission():
    with native.Material("dielectric", roughness=0.0, ior=1.5) as glass:
        s = glass.sample(direction(0), 0.5, 0.5, 0.01)  # u3 < F = 0.04
        assert s["flags"] == native.MATERIAL_REFLECTION | native.MATERIAL_DELTA
        assert s["pdf_w"] == pytest.approx(0.04, abs=1e-6)
        s = glass.sample(direction(0), 0.5, 0.5, 0.5)
        assert s["flags"] == native.MATERIAL_TRANSMISSION | native.MATERIAL_DELTA
        assert s["wi"] == pytest.approx([0, 0, -1], abs=1e-6)
        assert s["weight"][1] == pytest.approx(1 / 1.5 ** 2, rel=1e-5)
    with native.Material("thin-glass", tint_rgb=(0.5, 1, 1)) as window:
        s = window.sample(direction(0), 0.5, 0.5, 0.9)
        assert s["flags"] == native.MATERIAL_TRANSMISSION | native.MATERIAL_DELTA
        assert s["weight"] == pytest.approx([0.5, 1, 1], rel=1e-6)
    n, k = native.metal_ior("chromium")
    with native.Material("conductor", roughness=0.0, metal="chromium") as chrome:
        s = chrome.sample(direction(0), 0.1, 0.2, 0.3)
        r0 = ((n - 1) ** 2 + k ** 2) / ((n + 1) ** 2 + k ** 2)
        assert s["weight"] == pytest.approx(r0, rel=1e-5)
    with native.Material("emission", emission_rgb=(3, 2, 1)) as lamp:
        assert lamp.emission(direction(10)) == pytest.approx([3, 2, 1])
        assert lamp.emission(direction(170)) == pytest.approx([0, 0, 0])


def test_coat_mix_and_table():
    white = native.Material("lambert", color_rgb=(1, 1, 1))
    metal = native.Material("conductor", roughness=0.3, metal="gold")
    coat = native.Material("coat", base=white, roughness=0.1)
    mix = native.Material("mix", base=white, second=metal, mix_weight=0.25)
    wo, wi = direction(20), direction(40, 180)
    expected = 0.75 * white.evaluate(wo, wi) + 0.25 * metal.evaluate(wo, wi)
    assert mix.evaluate(wo, wi) == pytest.approx(expected, rel=1e-5)
    white.close()  # the coat and the mix hold copies
    assert coat.evaluate(wo, wi)[0] > 0
    # The table stores pi f_r; the material gives f_r cos.
    brdf = native.Brdf.bake("lambert", 8, albedo_rgb=(1, 1, 1))
    table = native.Material("table", table=brdf)
    assert table.evaluate(wo, wi)[1] == pytest.approx(wi[2] / math.pi, rel=1e-5)
    assert native.brdf_bake_default_nodes("car-paint") == (48, 160, 32)
    for m in (metal, coat, mix, table, brdf):
        m.close()


def test_errors():
    with pytest.raises(native.SunlitError) as error:
        native.Material("dielectric", ior=0.5)
    assert "ior" in str(error.value)
    with pytest.raises(native.SunlitError):
        native.Material("mix")
    with pytest.raises(ValueError):
        native.Material("plastic")
    with pytest.raises(ValueError):
        native.Material("lambert", shininess=3)
    with native.Material() as m:
        with pytest.raises(native.SunlitError) as error:
            m.evaluate([0, 0, 2], [0, 0, 1])
        assert "unit" in str(error.value)
        with pytest.raises(native.SunlitError):
            m.sample([0, 0, 1], 1.5, 0, 0)
