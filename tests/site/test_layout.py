"""Issue #17 item 3: every page survives a phone (400 px) and a desktop (1280 px).

Nothing in the main column may stick out of it (long inline code, tables, outputs) unless it
sits in a box that scrolls by itself; the page never scrolls sideways; at 1280 px no figure
is drawn narrower than its natural size while the column has room for it (the natural size
of a 2x PNG is its ``width`` attribute, half its pixels).
"""

from __future__ import annotations

import pytest
from site_browser import serve

_LAYOUT = """
(() => {
  const main = document.querySelector('main#main-content') || document.querySelector('main')
               || document.body;
  const col = main.getBoundingClientRect(), vw = document.documentElement.clientWidth;
  const right = Math.min(col.right, vw) + 1, left = Math.max(col.left, 0) - 1;
  const scrolls = el => {
    for (let p = el.parentElement; p && p !== main.parentElement; p = p.parentElement) {
      const o = getComputedStyle(p).overflowX;
      if (o === 'auto' || o === 'scroll' || o === 'hidden' || o === 'clip') return true;
    }
    return false;
  };
  const name = el => el.tagName.toLowerCase() + (el.id ? '#' + el.id : '') +
    (el.classList.length ? '.' + [...el.classList].slice(0, 2).join('.') : '');
  const out = [];
  for (const el of main.querySelectorAll('*')) {
    if (el.closest('mjx-assistive-mml')) continue;   // MathJax's off-screen copy for readers
    const s = getComputedStyle(el);
    if (s.visibility === 'hidden' || s.display === 'none' || s.position === 'fixed') continue;
    const r = el.getBoundingClientRect();
    if (r.width === 0 || r.height === 0) continue;
    if ((r.right > right || r.left < left) && !scrolls(el)) {
      const p = el.parentElement;
      const pr = p ? p.getBoundingClientRect() : null;
      if (pr && (pr.right > right || pr.left < left) && !scrolls(p)) continue;  // outermost only
      out.push({el: name(el), left: Math.round(r.left), right: Math.round(r.right),
                text: (el.textContent || '').trim().slice(0, 60)});
    }
  }
  const shrunk = [...main.querySelectorAll('img')].filter(i => i.complete && i.naturalWidth)
    .map(i => ({src: i.getAttribute('src').slice(-50),
                natural: parseFloat(i.getAttribute('width')) || i.naturalWidth,  // 2x PNGs
                drawn: Math.round(i.getBoundingClientRect().width),
                column: Math.round(i.parentElement.getBoundingClientRect().width)}));
  // a lab's code cell or printed output (written to 88 columns) that scrolls sideways
  const code = [...main.querySelectorAll('div.cell pre')]
    .filter(p => p.scrollWidth > p.clientWidth + 1)
    .map(p => ({cols: Math.max(...p.textContent.split('\\n').map(l => l.length)),
                text: p.textContent.trim().slice(0, 60)}));
  return {pageOverflow: document.documentElement.scrollWidth - vw,
          column: [Math.round(col.left), Math.round(col.right)], out: out, images: shrunk,
          code: code};
})()
"""


def layout_problems(rep: dict, width: int) -> list[str]:
    """What sticks out of the column, a sideways-scrolling page, figures drawn too small.

    ``rep`` is what ``_LAYOUT`` returns for a page opened at ``width`` CSS px. A figure whose
    natural width fits the column (at 1280 px only) must be drawn at that width at least.
    """
    problems = [f"{o['el']} sticks out of the column {rep['column']} at {o['left']}-"
                f"{o['right']} px: {o['text']!r}" for o in rep["out"]]
    if rep["pageOverflow"] > 1:
        problems.append(f"the page scrolls sideways by {rep['pageOverflow']} px")
    if width >= 1280:
        problems += [f"figure {i['src']} drawn {i['drawn']} px wide, natural {i['natural']} px"
                     for i in rep["images"]
                     if i["drawn"] + 1 < min(i["natural"], i["column"])]
        # 88 columns of code must show whole on a laptop (book/_static/ndclab.css)
        problems += [f"a code cell of {c['cols']} columns scrolls sideways: {c['text']!r}"
                     for c in rep.get("code", []) if c["cols"] <= 88]
    return problems


@pytest.mark.parametrize("width", [400, 1280])
def test_page_fits_its_column(browser, base_url, page, width):
    session = browser.open(base_url + page, width=width)
    try:
        rep = browser.evaluate(session, _LAYOUT)
    finally:
        browser.close_tab(session)
    assert layout_problems(rep, width) == [], f"{page} at {width} px"


def test_layout_checks_catch_faults(browser, tmp_path):
    """A long unbreakable inline code sticks out at 400 px; the same in a scrolling pre does
    not; an image squeezed to 100 px at 1280 px is caught; so is a lab code cell of 88
    columns that scrolls in its box."""
    from PIL import Image

    Image.new("RGB", (500, 50), "white").save(tmp_path / "fig.png")
    (tmp_path / "bad.html").write_text(
        '<html><head><meta name="viewport" content="width=device-width, initial-scale=1">'
        '</head><body><main id="main-content" style="width: 360px; margin: 0 20px">'
        '<p><code>' + "x" * 120 + '</code></p>'
        '<pre style="overflow-x: auto">' + "y" * 120 + '</pre>'
        '<div class="cell"><pre style="overflow-x: auto">' + "z" * 88 + '</pre></div>'
        '<img src="fig.png" style="width: 100px"></main></body></html>')
    server = serve(tmp_path)
    try:
        base = f"http://127.0.0.1:{server.server_address[1]}/"
        session = browser.open(base + "bad.html", width=400)
        rep = browser.evaluate(session, _LAYOUT)
        browser.close_tab(session)
    finally:
        server.shutdown()
        server.server_close()
    problems = layout_problems(rep, 1280)
    assert any("code" in p and "x" * 20 in p for p in problems), problems
    assert not any("y" * 20 in p for p in problems), problems
    assert any("fig.png drawn 100 px" in p for p in problems), problems
    assert any("scrolls sideways" in p and "the page" in p for p in problems), problems
    assert any("code cell of 88 columns" in p and "z" * 20 in p for p in problems), problems
