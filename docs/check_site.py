"""Check the built documentation as a reader sees it, offline, in headless Chromium.

Usage (from the repository root)::

    python docs/check_site.py                  # build into /tmp/vmtruss-docs, then check
                                               # (the README's build command, from the root)
    python docs/check_site.py --no-build DIR   # check an existing HTML build in DIR
    python docs/check_site.py --static-only    # no browser: the static checks only

Two kinds of checks, each printing one line per problem and exiting with status 1 if there is
any:

* **static** (:func:`static_problems`, also run by ``tests/test_docs_site.py`` on a small build):
  no page loads anything from the network (no ``http(s)://`` script, stylesheet or image), the
  MathJax the pages load is present in ``_static``, and every internal link (``href``/``src``
  to a file of the build, with its ``#anchor``) resolves;
* **browser** (:func:`browser_problems`, needs ``chromium``, Debian's package): the index, a
  theory page, a reproduction page and gallery pages are opened from ``file://`` with the network
  disabled; a script injected into a copy of each page waits for MathJax to finish and reports
  the number of typeset equations, any TeX left raw in the text (``\\(``, ``\\[``, ``$$``) and
  every image that failed to load. Chromium's ``--dump-dom`` returns the page after the script
  ran.

Browsers are not available on CI machines, so the browser part is this command, not a test.
"""

from __future__ import annotations

import argparse
import html.parser
import json
import pathlib
import re
import shlex
import shutil
import subprocess
import sys
import urllib.parse

ROOT = pathlib.Path(__file__).resolve().parents[1]

#: The pages opened in the browser, and whether each must contain typeset equations.
PAGES = {
    "index.html": False,
    "model.html": True,
    "reproduction/derivation.html": True,
    "auto_examples/plot_04_fig2_rod_precursor.html": True,
    "tutorials/plot_1_first_session.html": False,
}

_REMOTE = re.compile(r"^(https?:)?//", re.I)


class _Collector(html.parser.HTMLParser):
    """The ids, the loaded resources and the links of one HTML page."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.ids: set[str] = set()
        self.resources: list[tuple[str, str]] = []  # (tag, url) loaded by the page
        self.links: list[str] = []  # <a href>

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        for key in ("id", "name"):
            if a.get(key):
                self.ids.add(a[key])
        if tag == "a" and a.get("href"):
            self.links.append(a["href"])
        elif tag in ("script", "img", "iframe") and a.get("src"):
            self.resources.append((tag, a["src"]))
        elif tag == "link" and a.get("href") and "stylesheet" in (a.get("rel") or ""):
            self.resources.append((tag, a["href"]))


def _parse(path: pathlib.Path) -> _Collector:
    c = _Collector()
    c.feed(path.read_text(encoding="utf-8", errors="replace"))
    return c


def static_problems(builddir) -> list[str]:
    """Problems of an HTML build that need no browser (see the module docstring)."""
    builddir = pathlib.Path(builddir).resolve()
    pages = sorted(builddir.rglob("*.html"))
    if not pages:
        return [f"{builddir}: no HTML pages (was the documentation built?)"]
    parsed = {p: _parse(p) for p in pages}
    problems = []
    mathjax_seen = False
    for page, c in parsed.items():
        rel = page.relative_to(builddir)
        for tag, url in c.resources:
            if _REMOTE.match(url):
                problems.append(f"{rel}: <{tag}> loads {url} from the network")
            elif "mathjax" in url.lower():
                mathjax_seen = True
                target = (page.parent / urllib.parse.urlsplit(url).path).resolve()
                if not target.is_file():
                    problems.append(f"{rel}: MathJax {url} is not in the build")
        for url in c.links + [u for _, u in c.resources]:
            problem = _broken(builddir, page, url, parsed)
            if problem:
                problems.append(f"{rel}: {problem}")
    if not mathjax_seen:
        problems.append("no page loads MathJax: equations would show as raw TeX")
    return problems


def _broken(builddir, page, url, parsed) -> str | None:
    parts = urllib.parse.urlsplit(url)
    if parts.scheme or parts.netloc or url.startswith(("mailto:", "javascript:")):
        return None  # external: not followed (static_problems flags loaded remote resources)
    path = urllib.parse.unquote(parts.path)
    target = (page.parent / path).resolve() if path else page
    if not str(target).startswith(str(builddir)):
        return f"link {url} leaves the build"
    if target.is_dir():
        target = target / "index.html"
    if not target.exists():
        return f"broken link {url}"
    if parts.fragment and target.suffix == ".html":
        ids = parsed[target].ids if target in parsed else _parse(target).ids
        if urllib.parse.unquote(parts.fragment) not in ids:
            return f"broken anchor {url}"
    return None


# ----------------------------------------------------------------------------- the browser

_PROBE = """
<script>
(function () {
  function report(extra) {
    var imgs = Array.prototype.slice.call(document.images);
    var failed = imgs.filter(function (i) { return !(i.complete && i.naturalWidth > 0); })
                     .map(function (i) { return i.getAttribute('src'); });
    var walker = document.createTreeWalker(document.body, NodeFilter.SHOW_TEXT);
    var raw = [];
    while (walker.nextNode()) {
      var n = walker.currentNode, p = n.parentElement;
      if (p.closest('pre, code, script, style, mjx-container, .highlight')) continue;
      var m = n.nodeValue.match(/\\\\\\(|\\\\\\[|\\$\\$/);
      if (m) raw.push(n.nodeValue.trim().slice(0, 60));
    }
    var out = {images: imgs.length, failed_images: failed, raw_tex: raw,
               equations: document.querySelectorAll('mjx-container').length,
               mathjax: typeof MathJax !== 'undefined' && !!MathJax.startup};
    for (var k in extra) out[k] = extra[k];
    var pre = document.createElement('pre');
    pre.id = 'vmtruss-site-check';
    pre.textContent = JSON.stringify(out);
    document.body.appendChild(pre);
  }
  window.addEventListener('load', function () {
    if (typeof MathJax !== 'undefined' && MathJax.startup && MathJax.startup.promise) {
      MathJax.startup.promise.then(function () { report({}); },
                                   function (e) { report({error: String(e)}); });
    } else { report({}); }
  });
})();
</script>
"""

_RESULT = re.compile(r'<pre id="vmtruss-site-check">(.*?)</pre>', re.S)


def _chromium() -> str | None:
    for name in ("chromium", "chromium-browser", "google-chrome"):
        found = shutil.which(name)
        if found:
            return found
    return None


def browser_problems(builddir, pages=PAGES, *, timeout: float = 600.0) -> list[str]:
    """Open ``pages`` of the build in headless Chromium and report what a reader would see.

    ``timeout`` (seconds) is a hang guard per page, far above what a page takes on a busy
    machine; the pages' own waiting runs on Chromium's virtual time, not the wall clock."""
    import html as html_lib

    builddir = pathlib.Path(builddir).resolve()
    exe = _chromium()
    if exe is None:
        return ["no chromium found (Debian: apt-get install chromium)"]
    problems = []
    for rel, needs_math in pages.items():
        page = builddir / rel
        if not page.is_file():
            problems.append(f"{rel}: not in the build")
            continue
        probe = page.with_name(f".check-{page.name}")
        text = page.read_text(encoding="utf-8")
        probe.write_text(text.replace("</body>", _PROBE + "</body>"), encoding="utf-8")
        try:
            cmd = [
                exe, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
                "--allow-file-access-from-files", "--proxy-server=127.0.0.1:9",
                "--proxy-bypass-list=<-loopback>", "--virtual-time-budget=20000",
                "--dump-dom", probe.as_uri(),
            ]  # fmt: skip
            out = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout).stdout
        except subprocess.TimeoutExpired:
            problems.append(f"{rel}: chromium did not finish in {timeout:g} s")
            continue
        finally:
            probe.unlink(missing_ok=True)
        m = _RESULT.search(out)
        if m is None:
            problems.append(f"{rel}: the page did not finish loading (no check result)")
            continue
        r = json.loads(html_lib.unescape(m.group(1)))
        print(
            f"{rel}: {r['equations']} equations typeset, {r['images']} images, "
            f"{len(r['failed_images'])} failed, {len(r['raw_tex'])} raw TeX fragments"
        )
        problems += [f"{rel}: image {src} did not load" for src in r["failed_images"]]
        problems += [f"{rel}: raw TeX in the text: {t!r}" for t in r["raw_tex"]]
        if r.get("error"):
            problems.append(f"{rel}: MathJax failed: {r['error']}")
        if needs_math and (not r["mathjax"] or r["equations"] == 0):
            problems.append(f"{rel}: no equation was typeset")
    return problems


def documented_build(readme=ROOT / "README.md") -> tuple[str, list[str]]:
    """The documentation build as the README gives it: ``(install, argv)``, the install command
    before ``&&`` and the build command's words (``python -m sphinx ... docs OUTDIR``), run from
    the repository root. ``docs/quickstart.rst`` gives the same line."""
    text = pathlib.Path(readme).read_text(encoding="utf-8")
    section = text.split("\n## Documentation\n", 1)[1].split("\n## ", 1)[0]
    lines = [line for line in section.splitlines() if "-m sphinx " in line]
    if len(lines) != 1:
        raise ValueError(f"{readme}: expected one sphinx build line in Documentation: {lines}")
    install, _, command = lines[0].partition("&&")
    return install.strip(), shlex.split(command.split("#", 1)[0])


def build(builddir, *, gallery: bool = True) -> None:
    """Build the HTML documentation with the documented command (:func:`documented_build`: from
    the repository root, ``python -m sphinx`` with warnings as errors), into ``builddir``."""
    _, argv = documented_build()
    if argv[0] != "python":
        raise ValueError(f"the documented build does not start with python: {argv}")
    cmd = [sys.executable, *argv[1:-1]]  # the interpreter running this script
    if not gallery:
        cmd += ["-D", "sphinx_gallery_conf.plot_gallery=0"]
    subprocess.run([*cmd, str(pathlib.Path(builddir).resolve())], cwd=ROOT, check=True)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("builddir", nargs="?", default="/tmp/vmtruss-docs", help="HTML build folder")
    p.add_argument("--no-build", action="store_true", help="check an existing build")
    p.add_argument("--static-only", action="store_true", help="skip the browser checks")
    args = p.parse_args(argv)
    if not args.no_build:
        build(args.builddir)
    problems = static_problems(args.builddir)
    if not args.static_only:
        problems += browser_problems(args.builddir)
    for line in problems:
        print("problem:", line)
    print(f"{len(problems)} problems" if problems else "the site reads correctly offline")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
