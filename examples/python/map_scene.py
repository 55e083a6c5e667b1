"""Map a scene with vismatch and plot what it did: the picture, the tone curve against the
linear operator, and the veil of its foveal image (docs/python.md shows the output).

    python examples/python/map_scene.py [SCENE.hdr] [OUT.png]
"""

import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import vismatch

scene = sys.argv[1] if len(sys.argv) > 1 else "tests/data/valid/sunny-office.hdr"
out_path = sys.argv[2] if len(sys.argv) > 2 else "python-example.png"

picture = vismatch.read(scene)
pixels, report = vismatch.tonemap(picture)

# The tone curve the report records, and the linear operator through the log-average.
curve = np.array(report["mapping"])
hfov, vfov = report["input"]["fov_deg"]

# The foveal image and its veil (eq 9) on the same 1° grid, directions from the view.
fovea = vismatch.foveal_image(picture.pixels, (hfov, vfov))
rows, cols = fovea.shape
# A perspective view: sample centres evenly spaced on the image plane.
u = ((np.arange(cols) + 0.5) / cols * 2 - 1) * math.tan(math.radians(hfov / 2))
v = (1 - (np.arange(rows) + 0.5) / rows * 2) * math.tan(math.radians(vfov / 2))
tx, ty = np.meshgrid(u, v)
d = np.stack([tx, ty, np.ones_like(tx)], axis=-1).reshape(-1, 3)
d /= np.linalg.norm(d, axis=1, keepdims=True)
veil = vismatch.veil(d, fovea.reshape(-1)).reshape(rows, cols, 3)[..., 1]

fig, ax = plt.subplots(1, 3, figsize=(15, 4))
ax[0].imshow(pixels)
ax[0].set_title("vismatch.tonemap")
ax[0].axis("off")
ax[1].loglog(curve[:, 0], curve[:, 1], label="the mapping")
log_avg = math.exp(np.mean(np.log(np.maximum(fovea, 1e-6))))
lw = np.logspace(math.log10(curve[0, 0]), math.log10(curve[-1, 0]), 100)
ax[1].loglog(lw, np.clip(lw * 10 / log_avg, 1, 100), "--", label="linear operator")
ax[1].set_xlabel("world luminance, cd/m²")
ax[1].set_ylabel("display luminance, cd/m²")
ax[1].legend()
ax[1].set_title("tone curve")
im = ax[2].imshow(veil, cmap="inferno")
ax[2].set_title("veiling luminance, cd/m² (eq 9)")
ax[2].axis("off")
fig.colorbar(im, ax=ax[2])
fig.tight_layout()
fig.savefig(out_path, dpi=80)
print(f"wrote {out_path}: {report['contrast']['operator']}, {len(curve)} bins")
