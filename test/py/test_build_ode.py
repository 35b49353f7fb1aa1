"""tools/build_ode.sh refuses what it should before it builds anything (no network: file:// URLs)."""
import os
import subprocess
import tarfile

from tools_synth import REPO

SCRIPT = str(REPO / "tools" / "build_ode.sh")


def run(*args, env=None):
    return subprocess.run([SCRIPT] + list(args), capture_output=True, text=True, timeout=60,
                          env=dict(os.environ, **(env or {})))


def test_usage_errors_exit_2():
    r = run()
    assert r.returncode == 2 and "usage" in r.stderr
    h = run("--help")
    assert h.returncode == 0 and "warm starting" in h.stdout


def test_a_tarball_that_is_not_debians_is_refused_and_removed(tmp_path):
    fake = tmp_path / "ode.tar.gz"
    (tmp_path / "ode-0.16.2").mkdir()
    (tmp_path / "ode-0.16.2" / "README").write_text("not ODE\n")
    with tarfile.open(fake, "w:gz") as t:
        t.add(tmp_path / "ode-0.16.2", arcname="ode-0.16.2")
    out = tmp_path / "ode"
    r = run(str(out), env={"ODE_URL": fake.as_uri()})
    assert r.returncode == 1, r.stderr
    assert "does not match Debian's SHA-256" in r.stderr
    assert not (out / "ode_0.16.2.orig.tar.gz").exists() and not (out / ".ok").exists()
    assert not (out / "src").exists()


def test_a_failed_download_says_so(tmp_path):
    r = run(str(tmp_path / "ode"), env={"ODE_URL": (tmp_path / "missing.tar.gz").as_uri()})
    assert r.returncode == 1 and "download failed" in r.stderr
