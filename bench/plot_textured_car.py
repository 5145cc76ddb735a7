"""The textured test car (tests/blender/test_textured_render.py, case "car":
primitives with an image base colour, an ORM image, normal maps and an
alpha cabin, through Blender's glTF exporter and importer) rendered by
Cycles and by Sunlit in the same Blender, side by side with the 8 x 8 block
relative error the test judges, for docs/addon.md.

    SUNLIT_TEXTURED_CAR_OUT=car-3.4.npz blender -b --factory-startup \\
        --python-exit-code 1 -P tests/blender/test_textured_render.py
    SUNLIT_TEXTURED_CAR_OUT=car-5.0.npz BPY_PYTHON tests/blender/test_textured_render.py
    /usr/bin/python3 bench/plot_textured_car.py car-3.4.npz car-5.0.npz docs/img/textured-car.png
"""

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

BLOCK = 8


def display(rgb, scale):
    """Linear RGB to sRGB-encoded [0, 1] for the page, exposed by `scale`."""
    x = np.clip(rgb * scale, 0.0, 1.0)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * x ** (1 / 2.4) - 0.055)


def block_error(sunlit, cycles):
    """The test's block error: per 8 x 8 block, sum_c |S - C| / sum_c C
    (darker than 5 % of the mean block: against that 5 %)."""
    h, w = (cycles.shape[0] // BLOCK) * BLOCK, (cycles.shape[1] // BLOCK) * BLOCK

    def blocks(a):
        return a[:h, :w].reshape(h // BLOCK, BLOCK, w // BLOCK, BLOCK, 3).mean(axis=(1, 3))

    s, c = blocks(sunlit), blocks(cycles)
    total = c.sum(axis=-1)
    floor = 0.05 * total.mean()
    return np.abs(s - c).sum(axis=-1) / np.maximum(total, floor)


def main():
    *inputs, output = sys.argv[1:]
    rows = len(inputs)
    figure, axes = plt.subplots(rows, 3, figsize=(12, 3.3 * rows), squeeze=False)
    for row, path in enumerate(inputs):
        data = np.load(path)
        sunlit, cycles = data["sunlit"], data["cycles"]
        version = str(data["blender"])
        scale = 0.18 / max(float(np.median(cycles.mean(axis=-1))), 1e-6)
        error = block_error(sunlit, cycles)
        ratio = float(sunlit.sum() / cycles.sum())
        for col, (image, title) in enumerate(((cycles, "Cycles"), (sunlit, "Sunlit"))):
            ax = axes[row][col]
            ax.imshow(display(image, scale), interpolation="nearest")
            ax.set_title("%s, Blender %s" % (title, version))
            ax.set_xlabel("x (pixels)")
            ax.set_ylabel("y (pixels)")
        ax = axes[row][2]
        shown = ax.imshow(100.0 * error, cmap="magma", vmin=0.0, vmax=8.0,
                          extent=(0, error.shape[1] * BLOCK, error.shape[0] * BLOCK, 0),
                          interpolation="nearest")
        ax.set_title("8 x 8 block error\np90 %.2f %%, Sunlit / Cycles %.4f"
                     % (100.0 * float(np.percentile(error, 90)), ratio))
        ax.set_xlabel("x (pixels)")
        ax.set_ylabel("y (pixels)")
        figure.colorbar(shown, ax=ax, label="|Sunlit - Cycles| / Cycles (%)")
    figure.suptitle("The textured test car (image base colour, ORM, normal maps, alpha cabin; "
                    "imported from .glb),\nsame camera, sun and sky; linear radiance, exposed "
                    "alike per row")
    figure.tight_layout()
    figure.savefig(output, dpi=100)
    print("wrote %s" % output)


if __name__ == "__main__":
    main()
