"""Blunt Fin from ``datasets.load`` with Table 1 (a)'s view and transfer
function: the paper's 75 iterations, and the same image as
``curvipeel render`` with the same camera, transfer function and size (the
PNG's bytes and RGB, the float bits' sha256, every count)."""

import curvipeel
from conftest import COUNTS, REPO, read_json, read_png_rgb

CAMERA_FILE = REPO / "reference" / "views" / "a_bluntfin.json"
TF_FILE = REPO / "reference" / "tf" / "bluntfin.json"


def test_table_1_a_gives_the_papers_iterations_and_the_commands_image(bluntfin, cli, tmp_path):
    frame = curvipeel.render(
        bluntfin, camera=curvipeel.views.camera("a"), tf=curvipeel.views.tf("a"), size=256
    )
    paper = {r["view"]: r for r in curvipeel.published.table1()}["a"]
    # The paper's Table 1 (a): 75 iterations; this view reproduces it exactly.
    assert paper["iterations"] == 75
    assert frame.iterations == 75
    out, stats = tmp_path / "cli.png", tmp_path / "cli.json"
    cli("render", "--dataset", "bluntfin", "--camera", CAMERA_FILE, "--tf", TF_FILE,
        "--size", "256", "--out", out, "--stats", stats)
    recorded = read_json(stats)
    # The same bits: the float RGBA hash, the PNG bytes, the PNG's RGB.
    assert frame.stats["image"]["sha256"] == recorded["image"]["sha256"]
    assert frame.png() == out.read_bytes()
    assert (frame.image[..., :3] == read_png_rgb(out)).all()
    assert frame.image.shape == (256, 256, 4) and frame.image.dtype.name == "uint8"
    for key in COUNTS:
        assert frame.stats[key] == recorded[key], key
    assert frame.stats["camera"] == recorded["camera"]
    assert frame.stats["transfer_function"] == recorded["transfer_function"]
    assert frame.stats["sample_distance"] == recorded["sample_distance"] == paper["sample_distance"]
    # The same keys as the command's --stats (the record's and the frame's).
    assert set(frame.stats) == set(recorded)


def test_the_dataset_alone_is_render_dash_dash_dataset(bluntfin, cli, tmp_path):
    # No camera, transfer function or sample distance: the preset, which for
    # Blunt Fin is Table 1 (a), exactly as `render --dataset bluntfin`.
    frame = curvipeel.render(bluntfin)
    stats = tmp_path / "cli.json"
    cli("render", "--dataset", "bluntfin", "--out", tmp_path / "cli.png", "--stats", stats)
    recorded = read_json(stats)
    assert frame.stats["image"]["sha256"] == recorded["image"]["sha256"]
    assert frame.iterations == recorded["iterations"] == 75
    assert bluntfin.dataset == "bluntfin"
    assert bluntfin.scalar_name == "density (PLOT3D function 100)"
    assert frame.stats["inputs"] == recorded["inputs"]
    # The command's printout, Table 1's row beside the paper's included.
    assert "Table 1 (a) Blunt Fin" in frame.summary


def test_the_command_repeats_a_frame_rendered_from_python(bluntfin, cli, tmp_path):
    # The record of a Python frame names the command's flags: `render
    # --repeat` renders it again and compares the bits and every count.
    frame = curvipeel.render(bluntfin, camera=CAMERA_FILE, tf=TF_FILE, azimuth=10.0)
    assert frame.stats["options_given"] == ["camera", "tf", "azimuth", "dataset"]
    path = tmp_path / "python.json"
    frame.save_stats(path)
    p = cli("render", "--repeat", path)  # exits 1 when anything differs
    assert "image bits       the same" in p.stdout, p.stdout
    assert "counts           the same" in p.stdout, p.stdout
