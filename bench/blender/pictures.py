"""The paper's point in pictures (docs/addon.md, "Pictures"): the car with
car paint, chrome and glass under Blender's forest.exr and city.exr,
rendered four ways in the same Blender, one labelled strip per map:

    Cycles                the original map (the sun as the photograph holds it)
    Sunlit, mode OFF      the sun extracted as a parallel light, not corrected
    Sunlit, COMPENSATE    the sun raised to the IES clear-sky sun:sky ratio
    Sunlit, RECONSTRUCT   the sun given the IES clear-sky flux of a place and
                          time (below), the map calibrated on an open-sky pixel

Each panel has its own exposure (its median luminance to mid grey, as a
camera meters), shown in its label in EV against the Cycles panel: a
corrected sun is brighter light (+EV), and what the pictures compare is
the balance of sun and sky, the shadows' contrast. The places and times are
guesses, not the photographs' (docs/correction.md, "Blender's sunrise and
forest", uses the same), with "Fit time and azimuth" on.

    blender -b --factory-startup -P bench/blender/pictures.py -- [--quick] [--out docs/img]
"""

import argparse
import math
import os
import sys
import time

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import car_scene  # noqa: E402
import strip  # noqa: E402

# Assumed place and local time of each photograph (guesses).
PLACES = {
    "forest": dict(latitude=48.0, longitude=8.0, date="2024-09-20", time="09:00",
                   utc_offset=2.0, text="48.0 N 8.0 E, 2024-09-20 09:00 +02:00"),
    "city": dict(latitude=52.37, longitude=4.90, date="2024-06-21", time="11:00",
                 utc_offset=2.0, text="52.37 N 4.90 E, 2024-06-21 11:00 +02:00"),
}


def set_reconstruction(world, place):
    """world.sunlit for RECONSTRUCT at a place and a local time."""
    settings = world.sunlit
    settings.location = "COORDINATES"
    settings.latitude = place["latitude"]
    settings.longitude = place["longitude"]
    settings.date = place["date"]
    settings.time = place["time"]
    settings.utc_offset_mode = "VALUE"
    settings.utc_offset = place["utc_offset"]
    settings.fit = True
    settings.sky_type = "AUTO"
    settings.sky_pixel_mode = "AUTO"


def sun_summary(world):
    """The world's lighting summary (sun.lighting's cache: no new analysis)."""
    from sunlit.sun import lighting

    return lighting.world_lighting(world).summary


def render_strip(name, width, height, cycles_samples, sunlit_samples, folder):
    """The four panels of one bundled map; returns (labels, [rgb], notes)."""
    scene = car_scene.build("pictures", hdri=car_scene.bundled(name), strength=1.0,
                            rotation_deg=car_scene.SIDE_LIGHT_ROTATION_DEG[name],
                            interpolation="Closest", width=width, height=height)
    set_reconstruction(scene.world, PLACES[name])
    panels, labels, notes = [], [], []
    car_scene.set_cycles(scene, cycles_samples)
    rgb, seconds = car_scene.render(scene, os.path.join(folder, "%s-cycles.exr" % name))
    panels.append(rgb)
    labels.append("Cycles")
    notes.append("Cycles %d spp: %.1f s" % (cycles_samples, seconds))
    for mode, label in (("OFF", "Sunlit OFF"),
                        ("COMPENSATE", "Sunlit COMPENSATE"),
                        ("RECONSTRUCT", "Sunlit RECONSTRUCT")):
        car_scene.set_sunlit(scene, sunlit_samples, mode=mode)
        rgb, seconds = car_scene.render(scene, os.path.join(folder, "%s-%s.exr"
                                                            % (name, mode.lower())))
        summary = sun_summary(scene.world)
        scale = summary.get("scale", 1.0)
        panels.append(rgb)
        labels.append("%s, sun x%.3g" % (label, scale) if mode != "OFF" else label)
        notes.append("Sunlit %s %d spp: %.1f s, sun scale %.4g, %d warnings"
                     % (mode, sunlit_samples, seconds, scale,
                        len(summary.get("warnings", []))))
    return labels, panels, notes


def main():
    parser = argparse.ArgumentParser(description="the car under forest and city, 4 ways")
    parser.add_argument("--quick", action="store_true", help="small and few samples")
    parser.add_argument("--out", default=os.path.join(car_scene.ROOT, "docs", "img"))
    parser.add_argument("--maps", default="forest,city")
    args = parser.parse_args(car_scene.script_arguments())
    car_scene.enable_sunlit()
    width, height, cycles_samples, sunlit_samples = ((200, 150, 32, 16) if args.quick
                                                     else (400, 300, 512, 256))
    folder = car_scene.sky_folder()
    os.makedirs(args.out, exist_ok=True)
    for name in args.maps.split(","):
        started = time.perf_counter()
        labels, panels, notes = render_strip(name, width, height, cycles_samples,
                                             sunlit_samples, folder)
        scales = [strip.grey_card_scale(p) for p in panels]
        labels = ["%s, light %+.1f EV" % (text, round(math.log2(scales[0] / s), 1) + 0.0)
                  for text, s in zip(labels, scales)]
        picture = strip.strip([strip.srgb8(p, s) for p, s in zip(panels, scales)], labels,
                              "%s.exr; reconstruction at %s; exposure per panel (median "
                              "to mid grey); Blender %s" % (name, PLACES[name]["text"],
                                                           bpy.app.version_string),
                              label_px=max(11, height // 18))
        path = os.path.join(args.out, "car-%s.png" % name)
        strip.write_png(path, picture)
        means = ["%.4f" % float(np.mean(p @ strip.LUMA)) for p in panels]
        print("%s: wrote %s in %.0f s; mean luminance (Cycles, OFF, COMPENSATE, "
              "RECONSTRUCT) %s" % (name, path, time.perf_counter() - started,
                                   ", ".join(means)))
        for note in notes:
            print("  " + note)


if __name__ == "__main__":
    main()
