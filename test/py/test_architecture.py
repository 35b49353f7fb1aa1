"""docs/architecture.md's drawing of the layers is the tree: every folder it names exists,
and every folder of the repository (two levels down) is in it."""
import re
import subprocess
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def drawing():
    text = (REPO / "docs" / "architecture.md").read_text()
    section = text[text.index("## Layers"):]
    return section[section.index("```") + 3:section.index("```", section.index("```") + 3)]


def drawn_tree():
    """{top-level folder: {subfolders}} as drawn."""
    tree, top = {}, None
    for line in drawing().splitlines():
        m = re.match(r"^ ([a-z_]+)/\s", line)
        if m:
            top = m.group(1)
            tree[top] = set()
            rest = line[m.end():]
            if top in ("test", "docs"):  # their subfolders are listed on the line, as "name/"
                tree[top] |= set(re.findall(r"\b([a-z_]+)/", rest))
            continue
        m = re.match(r"^ [│ ]*[├└]── ([a-z_]+)/", line)
        if m and top:
            tree[top].add(m.group(1))
            continue
        if top in ("test", "docs"):
            tree[top] |= set(re.findall(r"\b([a-z_]+)/", line))
    return tree


def real_tree():
    files = subprocess.run(["git", "ls-files"], cwd=REPO, capture_output=True, text=True, check=True).stdout.split()
    tree = {}
    for f in files:
        parts = f.split("/")
        if len(parts) < 2 or parts[0].startswith("."):
            continue
        tree.setdefault(parts[0], set())
        if len(parts) > 2:
            tree[parts[0]].add(parts[1])
    return tree


def test_the_drawing_is_the_tree():
    drawn, real = drawn_tree(), real_tree()
    assert sorted(drawn) == sorted(real)
    for top in real:
        assert drawn[top] == real[top], top
