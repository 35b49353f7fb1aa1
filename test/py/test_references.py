"""The repository is self-contained: it cites no document outside itself, and every
citation of docs/reference/ names a file and a section that exist."""
import re
import subprocess
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
OUTSIDE = re.compile(r"paper-notes|hyq-model\.md|vcan-in-a-vm|\.\./shared|/work/shared")
CITE = re.compile(r"(?:docs/)?reference/(\w+)\.md((?:\s*§\d+(?:\.\d+)?(?:,)?)*)")


def tracked_text_files():
    out = subprocess.run(["git", "ls-files"], cwd=REPO, capture_output=True, text=True, check=True).stdout
    for name in out.split():
        p = REPO / name
        if "corpus/" in name or "regressions/" in name or p.suffix in (".png", ".urdf"):
            continue
        try:
            yield name, p.read_text()
        except (UnicodeDecodeError, OSError):
            continue


def sections(doc):
    text = (REPO / "docs" / "reference" / (doc + ".md")).read_text()
    return set(re.findall(r"^#+ §(\d+(?:\.\d+)?)\b", text, flags=re.M))


def test_no_citation_of_documents_outside_the_repository():
    bad = ["%s: %s" % (n, m.group(0)) for n, t in tracked_text_files() if n != "test/py/test_references.py"
           for m in OUTSIDE.finditer(t)]
    assert bad == []


def test_citations_of_docs_reference_exist():
    known = {p.stem: sections(p.stem) for p in (REPO / "docs" / "reference").glob("*.md") if p.stem != "README"}
    missing = []
    for name, text in tracked_text_files():
        for m in CITE.finditer(text):
            doc = m.group(1)
            if doc == "README":
                continue
            if doc not in known:
                missing.append("%s: no docs/reference/%s.md" % (name, doc))
                continue
            for sec in re.findall(r"§(\d+(?:\.\d+)?)", m.group(2)):
                if sec not in known[doc]:
                    missing.append("%s: docs/reference/%s.md has no §%s" % (name, doc, sec))
    assert missing == []
