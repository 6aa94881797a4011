"""The README and the manual in docs/: every link leads somewhere, the README stays short,
its Python snippets stand alone."""
import ast
import builtins
import importlib
import pathlib
import re

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
# [text](target) and ![alt](target); a target ends at whitespace or ")".
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)")
PYTHON = re.compile(r"^```python\n(.*?)^```", re.S | re.M)
SNIPPETS = [(page, page.read_text()[:m.start()].count("\n") + 1, m.group(1))
            for page in PAGES for m in PYTHON.finditer(page.read_text())]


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


@pytest.mark.parametrize("page, line, code", SNIPPETS,
                         ids=[f"{p.name}:{n}" for p, n, _ in SNIPPETS])
def test_every_python_snippet_of_the_manual_runs_on_its_own(page, line, code):
    """A reader copies one snippet: every name it reads, it imports or makes
    itself, and what it imports is there (the files it reads are the runs
    the manual's commands make)."""
    tree = ast.parse(code)
    made = set(dir(builtins))
    for node in ast.walk(tree):
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            made |= {(alias.asname or alias.name).split(".")[0] for alias in node.names}
        elif isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store):
            made.add(node.id)
    read = {node.id for node in ast.walk(tree)
            if isinstance(node, ast.Name) and isinstance(node.ctx, ast.Load)}
    assert not read - made, f"{page.name}:{line}: {sorted(read - made)} not defined"
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            module = importlib.import_module(node.module)
            missing = [a.name for a in node.names if not hasattr(module, a.name)]
            assert not missing, f"{page.name}:{line}: {node.module} has no {missing}"
