"""A constant medium through one cell, given as numpy arrays, against its
closed form: opacity 1 − (1 − a)^(L/u) for a chord L, opacity a per unit
length u, premultiplied colour c times that opacity; zero off the cell.

And two disjoint blocks of different media one behind the other: the
transmittances multiply (T = T_front · T_back) and the front block's
colour is laid over the back's, an identity no renderer supplies.
"""

import numpy as np

import curvipeel
from conftest import box

SIZE = 64
# Half the view's height in world units (orthographic), centred on the box.
SCALE = 0.75
PIXEL = 2 * SCALE / SIZE

# Head-on orthographic view down −z of the box [0, 1] × [0, 0.5] × [0, 2]:
# every ray through the cell crosses it along z, L = 2. The box is not a
# cube, so nodes read in another axis order (k fastest, say) give another
# silhouette and chord, and fail here.
CAMERA = {
    "position": [0.5, 0.25, 6.0],
    "focal_point": [0.5, 0.25, 1.0],
    "view_up": [0.0, 1.0, 0.0],
    "parallel_projection": True,
    "parallel_scale": SCALE,
}


def pixel_centres():
    """World (x, y) of each pixel centre, top row first."""
    c = (np.arange(SIZE) + 0.5 - SIZE / 2) * PIXEL
    x = 0.5 + c[None, :].repeat(SIZE, 0)
    y = 0.25 - c[:, None].repeat(SIZE, 1)
    return x, y


def inside(x, y, margin):
    return (x > margin) & (x < 1 - margin) & (y > margin) & (y < 0.5 - margin)


def outside(x, y, margin):
    return (x < -margin) | (x > 1 + margin) | (y < -margin) | (y > 0.5 + margin)


# Vertices snap to 1/256 px: a pixel centre within 2/256 px of the
# silhouette may fall either side of it; those pixels are not compared.
MARGIN = 2 / 256 * PIXEL

# The error a pixel may carry: each of the two faces' window depths is
# stored in 24 bits (half a step, 0.5 / (2^24 − 1)) after an f32 transform
# (2 ulp of 1.0, 2.4e-7, as tests/render_closed_form.rs measured), over the
# clipping range's depth span (the box's 2 plus the camera's 1 % margins
# each side: 2.04); the chord error times κ ≤ 1 bounds the opacity's
# change; plus 1e-6 for the f32 image and its accumulation.
DEPTH_SPAN = 2.0 * 1.02
CHORD_ERROR = 2 * (0.5 / (2**24 - 1) + 2.4e-7) * DEPTH_SPAN
BOUND = 1.0 * CHORD_ERROR + 1e-6


def constant_tf(colour, opacity):
    r, g, b = colour
    return {"RGBPoints": [0, r, g, b, 1, r, g, b], "Points": [0, opacity, 0.5, 0, 1, opacity, 0.5, 0]}


def test_one_cell_of_constant_medium_from_numpy_is_the_closed_form():
    opacity, colour = 0.3, (1.0, 0.5, 0.25)
    nodes = box(1.0, 0.5, 2.0)
    scalars = np.full((2, 2, 2), 0.5)
    frame = curvipeel.render(nodes, scalars, camera=CAMERA, tf=constant_tf(colour, opacity), size=SIZE)
    assert frame.stats["stuck_rays"] == 0
    x, y = pixel_centres()
    alpha = 1 - (1 - opacity) ** 2.0  # L = 2, unit length 1
    got = frame.rgba
    lit = inside(x, y, MARGIN)
    # The cell covers 1 × 0.5 of the 1.5 × 1.5 view: about 22 % of 64².
    assert lit.sum() >= 800, lit.sum()
    err_alpha = np.abs(got[lit][:, 3] - alpha).max()
    assert err_alpha <= BOUND, f"opacity error {err_alpha:.2e} > {BOUND:.2e}"
    for c in range(3):
        err = np.abs(got[lit][:, c] - colour[c] * alpha).max()
        assert err <= BOUND, f"colour {c}: error {err:.2e} > {BOUND:.2e}"
    dark = outside(x, y, MARGIN)
    assert (got[dark] == 0).all(), "a pixel off the cell is lit"
    # The 8-bit image is the float one rounded, as the PNG is.
    assert (frame.image == np.round(np.clip(got, 0, 1) * 255).astype(np.uint8)).all()


def test_two_disjoint_blocks_of_two_media_multiply_their_transmittances():
    # Back block: z in [0, 1], scalar 0; front block: z in [1.5, 2.5],
    # scalar 1, apart from it: each ray leaves the front block and re-enters
    # the back one (§3.2's farthest entry). The transfer function gives each
    # its own colour and opacity.
    back = box(1.0, 0.5, 1.0)
    front = box(1.0, 0.5, 1.0)
    front[..., 2] += 1.5
    a_back, c_back = 0.4, (0.2, 0.4, 1.0)
    a_front, c_front = 0.25, (1.0, 0.6, 0.2)
    tf = {
        "RGBPoints": [0, *c_back, 1, *c_front],
        "Points": [0, a_back, 0.5, 0, 1, a_front, 0.5, 0],
    }
    blocks = [(back, np.zeros((2, 2, 2))), (front, np.ones((2, 2, 2)))]
    camera = dict(CAMERA, focal_point=[0.5, 0.25, 1.25])
    frame = curvipeel.render(blocks, camera=camera, tf=tf, size=SIZE)
    assert frame.stats["stuck_rays"] == 0
    # Nothing joins the two blocks; the rays through both re-enter.
    assert frame.stats["joins"]["faces"]["matched_face_pairs"] == 0
    x, y = pixel_centres()
    lit = inside(x, y, MARGIN)
    assert lit.sum() >= 800
    assert frame.stats["rays_with_reentry"] >= lit.sum()
    t_front, t_back = 1 - a_front, 1 - a_back  # L = 1 in each
    alpha = 1 - t_front * t_back
    colour = [c_front[c] * (1 - t_front) + t_front * c_back[c] * (1 - t_back) for c in range(3)]
    got = frame.rgba[lit]
    # Four faces' depths, each bound as above, over the 2.5-deep span.
    bound = 2 * CHORD_ERROR * 2.5 / 2.0 + 1e-6
    assert np.abs(got[:, 3] - alpha).max() <= bound
    for c in range(3):
        assert np.abs(got[:, c] - colour[c]).max() <= bound, f"colour {c}"
    assert (frame.rgba[outside(x, y, MARGIN)] == 0).all()
