"""The gallery page has a table of contents with an anchor per figure (issue 18, section 4:
the page is 30,000 px tall and had none)."""

from __future__ import annotations

import re

from tonekit.gallery import load_scene, scene_names
from tonekit.gallery.report import FigureResult, write_index


def _page(tmp_path, passed=True):
    results = []
    for fid in scene_names():
        checks = [{"metric": "m", "value": 1.0, "expect": ">= 0", "passed": passed, "why": ""}]
        results.append(FigureResult(scene=load_scene(fid), checks=checks))
    meta = {"size": 64, "device": "test", "render_seconds": 1.0}
    write_index(tmp_path / "index.html", results, meta, None)
    return (tmp_path / "index.html").read_text(), results


def test_contents_link_every_figure_in_page_order(tmp_path):
    html, results = _page(tmp_path)
    nav = re.search(r'<nav class="toc"[^>]*>(.*?)</nav>', html, flags=re.S)
    assert nav is not None, "no table of contents"
    links = re.findall(r'<a href="#([^"]+)"', nav.group(1))
    ids = [r.scene.id for r in results]
    assert links == [*ids, "table1"]
    # every link lands on an element of the page, after the contents, in the same order
    positions = [html.index(f'id="{i}"') for i in links]
    assert positions == sorted(positions) and positions[0] > nav.end()
    for r in results:  # the contents say what each figure is, and whether it passed
        entry = re.search(rf'<a href="#{r.scene.id}">(.*?)</a>', nav.group(1), flags=re.S)
        assert r.scene.title.split(":")[0][:20] in entry.group(1).replace("&#x27;", "'")
    assert nav.group(1).count("PASS") == len(results)


def test_each_figure_has_its_own_anchor_and_a_way_back(tmp_path):
    html, results = _page(tmp_path, passed=False)
    for r in results:
        fid = r.scene.id
        assert re.search(rf'<h2><a class="anchor" href="#{fid}"', html), fid
    assert html.count('href="#contents"') >= len(results)
    assert 'id="contents"' in html
    nav = re.search(r'<nav class="toc"[^>]*>(.*?)</nav>', html, flags=re.S).group(1)
    assert nav.count("FAIL") == len(results)
