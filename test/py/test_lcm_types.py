"""The .lcm record types read right in lcm-gen's output: every field carries
its comment on the line before it -- where lcm-gen (1.5, the version the
Python lcm package pins) attaches a comment -- and the generated C header
shows each field with its own comment."""
import re
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
LCM_GEN = REPO / ".venv" / "bin" / "lcm-gen"
TYPES = sorted((REPO / "hal" / "lcmtypes").glob("*.lcm"))


def lcm_fields(path):
    """[(field, comment)] of a .lcm struct: the // lines right before each field."""
    body = path.read_text()
    body = body[body.index("{") + 1:body.rindex("}")]
    out, pending = [], []
    for line in body.splitlines():
        s = line.strip()
        if s.startswith("//"):
            pending.append(s[2:].strip())
        elif s:
            m = re.match(r"\w+\s+(\w+)\s*(?:\[\s*\d+\s*\])?\s*;\s*(//.*)?$", s)
            assert m, (path.name, s)
            assert not m.group(2), "%s: the comment of %s is after it (lcm-gen gives it to the next field)" % (
                path.name, m.group(1))
            out.append((m.group(1), " ".join(pending)))
            pending = []
        else:
            pending = []
    return out


@pytest.mark.parametrize("lcm", TYPES, ids=[p.name for p in TYPES])
def test_every_field_has_its_comment_in_lcm_gen_output(lcm, tmp_path):
    fields = lcm_fields(lcm)
    assert fields and all(c for _, c in fields), [f for f, c in fields if not c]
    if not LCM_GEN.exists():
        pytest.skip("no lcm-gen in .venv")
    subprocess.run([str(LCM_GEN), "-c", "--c-cpath", str(tmp_path), "--c-hpath", str(tmp_path), str(lcm)],
                   check=True, capture_output=True)
    header = next(tmp_path.glob("*.h")).read_text()
    struct = header[header.index("struct _"):]
    got = {m.group(2): " ".join(w.strip(" *") for w in m.group(1).splitlines()
                                if w.strip(" *") and not w.strip(" *").startswith("LCM Type:"))
           for m in re.finditer(r"/\*\*(.*?)\*/\s*\n\s*\w+\**\s+\**(\w+)(?:\[\d+\])?;", struct, re.S)}
    for name, comment in fields:
        assert got.get(name) == comment, (name, got.get(name), comment)
