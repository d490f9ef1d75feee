"""Tables 1 and 2 and the trace from Python, against the command's and
the paper's numbers."""

import json

import curvipeel
from conftest import read_json


def test_published_tables_are_the_papers():
    t1 = {r["view"]: r for r in curvipeel.published.table1()}
    # Copied from the paper's Table 1 and 2 by hand.
    assert (t1["a"]["iterations"], t1["d"]["iterations"], t1["d"]["rendered_cells"]) == (75, 184, 1016262)
    t2 = {r["name"]: r for r in curvipeel.published.table2()}
    assert t2["Blunt Fin"]["cells"] == 37479


def test_table2_from_the_files_matches_the_paper():
    rows = {r["name"]: r for r in curvipeel.table2()}
    fin = rows["Blunt Fin"]
    assert fin["cells"] == fin["published_cells"] == 37479
    assert fin["grid_type"] == "curvilinear"
    assert "matches the paper" in fin["note"]
    # Delta Wing could not be had: no computed number.
    assert rows["Delta Wing"]["cells"] is None


def test_table1_row_a_is_the_commands_row():
    (row,) = curvipeel.table1("a", check=True)
    assert row["view"] == "a" and row["paper"]["iterations"] == 75
    assert row["stats"]["iterations"] == 75
    # README's Table 1: RMSE 1.1e-6 against the exact reference; within
    # one 8-bit level (1/255) is the project's bound for a view.
    assert row["error_rmse"] < 1 / 255 and row["error_max"] < 1 / 255
    assert row["check"] and all(c["within"] for c in row["check"]), row["check"]


def test_trace_is_the_commands_trace(cli, tmp_path):
    traced = curvipeel.trace(rays=[(32, 32)])
    out = tmp_path / "trace"
    p = cli("trace", "--ray", "32,32", "--out", out)
    cmd = read_json(out / "trace.json")
    assert (traced.iterations, traced.rendered_cells) == (cmd["iterations"], cmd["rendered_cells"])
    assert f"{traced.iterations} iterations, {traced.rendered_cells} rendered cells" in p.stdout
    assert traced.records == cmd["counters"]
    assert traced.rays == cmd["rays"] and len(traced.rays) == 1
    assert len(traced.records) == traced.iterations + 1  # the entry, then each iteration
    assert traced.layer(0, "ids").shape == (64, 64, 3)
    assert traced.layer(traced.iterations, "image").any()
    html = traced._repr_html_()
    assert html.startswith("<iframe srcdoc=") and "curvipeel trace" in html
    page = traced.html()
    assert page.lstrip().lower().startswith("<!doctype html")
    files = traced.save(tmp_path / "again")
    assert any(f.endswith("index.html") for f in files)
    assert json.loads((tmp_path / "again" / "trace.json").read_text())["counters"] == cmd["counters"]


def test_trace_of_a_dataset_records_the_chosen_ray(bluntfin):
    traced = curvipeel.trace(bluntfin, size=32, rays=[(16, 16)])
    assert traced.end.startswith("finished")
    assert traced.rays[0]["x"] == 16 and traced.rays[0]["records"]
