"""After an HTML build, every relative link and image of the site's pages must reach a file of
the site, and a link's ``#fragment`` an element of that page with that id. A broken one
is a warning (so a build error under -W). Links with a scheme (https:, mailto:) are not
followed: the build is offline.
"""

from __future__ import annotations

from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit


class _Page(HTMLParser):
    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.ids: set[str] = set()
        self.links: list[str] = []

    def handle_starttag(self, tag, attrs):
        attributes = dict(attrs)
        for key in ("id", "name"):
            if attributes.get(key):
                self.ids.add(attributes[key])
        for key in ("href", "src"):
            if tag in ("a", "img", "link", "script") and attributes.get(key):
                self.links.append(attributes[key])


def broken_links(root: Path) -> list[str]:
    """'page: link' for each relative link under `root` whose file or fragment is missing."""
    pages: dict[Path, _Page] = {}

    def parsed(path: Path) -> _Page:
        if path not in pages:
            page = _Page()
            page.feed(path.read_text(encoding="utf-8", errors="replace"))
            pages[path] = page
        return pages[path]

    broken = []
    for path in sorted(root.rglob("*.html")):
        if path.relative_to(root).parts[0].startswith("_"):  # the theme's templates in _static
            continue
        for link in parsed(path).links:
            parts = urlsplit(link)
            if parts.scheme or parts.netloc or link.startswith("//"):
                continue
            target = (path.parent / unquote(parts.path)).resolve() if parts.path else path
            if target.is_dir():
                target = target / "index.html"
            if not target.is_file():
                broken.append(f"{path.relative_to(root)}: {link}")
            elif parts.fragment and target.suffix == ".html" and parts.fragment not in parsed(target).ids:
                broken.append(f"{path.relative_to(root)}: {link}")
    return broken


def setup(app):
    from sphinx.util import logging

    logger = logging.getLogger(__name__)

    def build_finished(app, exception):
        if exception is None and app.builder.format == "html":
            for entry in broken_links(Path(app.outdir)):
                logger.warning("broken internal link: %s", entry)

    app.connect("build-finished", build_finished)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
