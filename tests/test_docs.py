"""The README and the manual in docs/: every link leads somewhere, the README stays short."""
import pathlib
import re

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
# [text](target) and ![alt](target); a target ends at whitespace or ")".
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)")


def anchors(page):
    """GitHub's anchors of a page's headings: lower case, punctuation dropped,
    spaces to hyphens."""
    names = set()
    for line in page.read_text().splitlines():
        if line.startswith("#"):
            title = line.lstrip("#").strip().lower()
            title = re.sub(r"[^\w\- ]", "", title)
            names.add(title.replace(" ", "-"))
    return names


def links(page):
    return [m.group(1) for m in LINK.finditer(page.read_text())]


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_every_link_of_a_page_leads_somewhere(page):
    broken = []
    for target in links(page):
        if re.match(r"[a-z]+://", target):
            continue  # the web is not checked here
        path, _, anchor = target.partition("#")
        file = (page.parent / path).resolve() if path else page
        if not file.exists():
            broken.append(f"{target}: no such file")
        elif anchor and file.suffix == ".md" and anchor not in anchors(file):
            broken.append(f"{target}: no heading #{anchor} in {file.name}")
    assert not broken, f"{page.name}: " + "; ".join(broken)


def test_the_manual_is_in_docs_and_the_readme_links_every_page():
    readme = set(links(ROOT / "README.md"))
    for name in ("floe", "acoustics", "studies", "identification", "benchmarks", "formats"):
        assert (ROOT / "docs" / f"{name}.md").is_file()
        assert f"docs/{name}.md" in readme, f"README does not link docs/{name}.md"


def test_the_readme_reads_in_five_minutes():
    assert len((ROOT / "README.md").read_text().splitlines()) <= 250


def test_every_page_a_docstring_cites_is_in_docs():
    cited = set()
    for path in ROOT.glob("**/*.py"):
        cited |= {(path.relative_to(ROOT), m) for m in re.findall(r"docs/[\w.-]+\.md",
                                                                  path.read_text())}
    missing = sorted(f"{path}: {page}" for path, page in cited if not (ROOT / page).is_file())
    assert cited and not missing, missing
